"""The report's PDF: the HTML document typeset by WeasyPrint (which needs the Pango text
libraries of the operating system). Only data: URIs are loaded; any other reference is
refused, so making the PDF never touches the network or the file system."""

from __future__ import annotations

import logging
import threading
from typing import Any

from notchtube.app.report._collect import ReportError

_PDF_LOCK = threading.Lock()
"""One PDF is typeset at a time in the process (Pango and fontconfig are not reliably
thread-safe; the dashboard builds reports on several tabs' task threads)."""
PANGO_HINT = (
    "on Debian/Ubuntu install them with `apt-get install libpango-1.0-0 libpangoft2-1.0-0 "
    "libharfbuzz0b` (WeasyPrint's system libraries)"
)


def _weasyprint() -> Any:
    """The weasyprint module, or a ReportError saying what is missing."""
    try:
        import weasyprint
        import weasyprint.urls
    except ImportError as exc:
        raise ReportError(
            "--pdf", f"the PDF needs the WeasyPrint package ({exc}); pip install weasyprint"
        ) from None
    except OSError as exc:  # its cffi bindings could not load Pango / GObject
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise ReportError(
            "--pdf", f"WeasyPrint cannot load its system libraries ({first}); {PANGO_HINT}"
        ) from None
    return weasyprint


def html_to_pdf(html: str) -> bytes:
    """PDF bytes of a self-contained HTML document (A4 pages as its CSS sets them)."""
    weasyprint = _weasyprint()
    # WeasyPrint logs unsupported CSS and font subsetting at WARNING/INFO: not the user's
    # concern (unless the application configured these loggers itself).
    for name in ("weasyprint", "fontTools"):
        logger = logging.getLogger(name)
        if logger.level == logging.NOTSET:
            logger.setLevel(logging.ERROR)
    try:
        # data: URIs only (the report embeds everything): no network, no file system
        fetcher = weasyprint.urls.URLFetcher(allowed_protocols={"data"})
        document = weasyprint.HTML(string=html, url_fetcher=fetcher)
        with _PDF_LOCK:
            data: bytes = document.write_pdf()
    except OSError as exc:  # e.g. a font file that cannot be read
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise ReportError("--pdf", f"could not typeset the PDF: {first}") from None
    return data
