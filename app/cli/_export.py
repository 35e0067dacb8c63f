"""Handler of `notchtube export`: manufacturing and review files (STL, 3MF, GLB, DXF,
SVG), straight or bent and coloured."""

from __future__ import annotations

import argparse

from notchtube.app.cli._inputs import UsageError, design_file, load_design
from notchtube.app.cli._output import emit
from notchtube.solvers.design import DesignError


def cmd_export(args: argparse.Namespace) -> int:
    from notchtube.geometry.errors import GeometryError
    from notchtube.geometry.export import export_files
    from notchtube.geometry.review import vertex_colours
    from notchtube.geometry.tube import tube_mesh
    from notchtube.solvers.bending import solve

    design = load_design(args)
    targets = {
        "stl": args.stl,
        "threemf": args.threemf,
        "glb": args.glb,
        "dxf": args.dxf,
        "svg": args.svg,
    }
    if not any(targets.values()):
        raise UsageError("export: name at least one file: --stl, --3mf, --glb, --dxf or --svg")
    chain = colours = None
    mode = args.colour or ("utilisation" if args.deformed else "sections")
    try:
        if args.deformed or mode != "sections":
            state = solve(design, args.bending_tension, args.gripper_tension, with_influence=False)
            chain = state.chain if args.deformed else None
            colours = vertex_colours(tube_mesh(design), state, mode)
        result = export_files(
            design,
            deformed=args.deformed,
            chain=chain,
            colours=colours,
            inputs=[("design", design_file(args))],
            kerf=args.kerf,
            **targets,
        )
    except GeometryError as exc:
        raise DesignError("export", str(exc).removeprefix("export: ")) from None
    data = {"files": result.files, "deformed": bool(args.deformed), "kerf": args.kerf}

    def text() -> str:
        return "\n".join(f"wrote {path} ({size} bytes)" for path, size in result.files.items())

    emit(args, data, text)
    return 0
