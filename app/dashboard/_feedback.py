"""Browser-side feedback of the panels, run through `_page.PageScript` (the only way this
dashboard runs JavaScript): an honest upload toast and the marking of rejected inputs.

viser's client shows "File uploaded successfully." (with a check mark) as soon as the
bytes of an upload have arrived, before the server has read them; a design the project
then rejects would carry a green toast beside the error. `UPLOAD_TOAST_JS` rewrites that
toast to "Received; checking…" (no check mark) whenever it appears; the session shows the
verdict as its own notification. Only source text of this module and values passed
through `js_string` go into the scripts.
"""

from __future__ import annotations

import json
from collections.abc import Sequence

from notchtube.app.dashboard._page import js_string

VIEWER_UPLOAD_TEXT = "File uploaded successfully."
"""What viser's UploadButton puts in its toast when the bytes have arrived."""
RECEIVED_TEXT = "Received; checking…"
"""What the toast says instead: the server has the file and is checking it."""
MARK_SECONDS = 6.0
"""How long a rejected input stays outlined, s."""

UPLOAD_TOAST_JS = """
if (!window.__notchtubeUploadToast) {
  window.__notchtubeUploadToast = true;
  const from = __FROM__, to = __TO__;
  const fix = () => {
    for (const box of document.querySelectorAll('.mantine-Notification-description')) {
      const walker = document.createTreeWalker(box, NodeFilter.SHOW_TEXT);
      let found = false;
      for (let n = walker.nextNode(); n; n = walker.nextNode()) {
        if (n.nodeValue.trim() === from) { n.nodeValue = to; found = true; }
      }
      if (!found) continue;
      const root = box.closest('.mantine-Notification-root');
      if (!root) continue;
      root.setAttribute('data-notchtube-upload', 'received');
      const icon = root.querySelector('.mantine-Notification-icon');
      if (icon) icon.style.display = 'none';
    }
  };
  new MutationObserver(fix).observe(document.body, {
    childList: true, subtree: true, characterData: true,
  });
  fix();
}
""".replace("__FROM__", js_string(VIEWER_UPLOAD_TEXT)).replace("__TO__", js_string(RECEIVED_TEXT))
"""Installs (once per page) the observer that rewrites viser's upload toast."""


def mark_inputs_js(labels: Sequence[str], seconds: float = MARK_SECONDS) -> str:
    """A script that outlines the inputs labelled `labels` in red for `seconds` and puts
    `data-notchtube-rejected` on them (the labels are passed as data, never as code)."""
    data = js_string(json.dumps(list(labels)))
    return """
(() => {
  const labels = JSON.parse(__DATA__);
  for (const label of document.querySelectorAll('label')) {
    if (!labels.includes(label.textContent.trim())) continue;
    let box = label.parentElement;
    while (box && !box.querySelector('input')) box = box.parentElement;
    if (!box) continue;
    box.setAttribute('data-notchtube-rejected', '1');
    box.style.outline = '2px solid #e03131';
    box.style.outlineOffset = '2px';
    box.style.borderRadius = '4px';
    setTimeout(() => {
      box.style.outline = '';
      box.removeAttribute('data-notchtube-rejected');
    }, __MS__);
  }
})();
""".replace("__DATA__", data).replace("__MS__", str(int(seconds * 1000)))
