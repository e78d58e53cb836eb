#!/usr/bin/env python3
"""Checks that the library's concerns form a stack: a file under include/imucal/<concern>/ or
src/<concern>/ includes only its own concern's headers and those of concerns in lower layers.
Headers are included as "imucal/<concern>/NAME.hpp" (the installed ones, include/) or
"<concern>/NAME.hpp" (the project's own, beside their sources in src/).
Two concerns of one layer never include each other, so no include cycle can form. The README's
picture ("The layers") shows the same table.

usage: tools/check_layers.py [SOURCE_DIR]     exit 0 when every include goes down, 1 otherwise
"""
import pathlib
import re
import sys

# bottom to top; a concern may use every concern of a lower line
LAYERS = [
    ["core"],                             # samples, ticks, units, errors, option and JSON readers, the log
    ["math", "io"],                       # rotations and statistics; files, CSV and atomic writes
    ["reference", "protocol", "sim"],     # gravity and field references; wire decoders; the simulator
    ["filter", "capture"],                # the calibrators; recorded captures and their player
    ["pipeline", "client", "autopilot"],  # resampling and the device pipeline; the client library; autopilot parameters
    ["transport"],                        # device readers: serial, hidraw, SocketCAN, replay
    ["api", "service"],                   # the JSON-RPC server; the service manager
    ["daemon"],                           # devices, worker, state files, configuration
    ["imucald"],                          # the daemon's program
]
LAYER_OF = {concern: level for level, names in enumerate(LAYERS) for concern in names}
INCLUDE = re.compile(r'^\s*#\s*include\s+"(?:imucal/([a-z_]+)(?:/|\.hpp")|([a-z_]+)/)', re.MULTILINE)


def concern_of(path: pathlib.Path, root: pathlib.Path):
    parts = path.relative_to(root).parts
    if parts == ("include", "imucal", "client.hpp"):  # the client library's one header
        return "client"
    if parts[:2] == ("include", "imucal") and len(parts) > 3:
        return parts[2]
    if parts[0] == "src" and len(parts) > 2:
        return parts[1]
    return None


def main() -> int:
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".").resolve()
    files = sorted(p for d in ("include/imucal", "src") for p in (root / d).rglob("*")
                   if p.suffix in (".hpp", ".cpp", ".h"))
    problems = []
    for path in files:
        concern = concern_of(path, root)
        if concern is None:
            if path.parent == root / "include" / "imucal":
                problems.append(f"{path.relative_to(root)}: headers belong in a concern's folder")
            continue
        if concern not in LAYER_OF:
            problems.append(f"{path.relative_to(root)}: concern '{concern}' is not in the layer table")
            continue
        found = INCLUDE.findall(path.read_text(encoding="utf-8"))
        for used in sorted({installed or own for installed, own in found}):
            if used == concern:
                continue
            if used not in LAYER_OF:
                problems.append(f"{path.relative_to(root)}: includes unknown concern '{used}'")
            elif LAYER_OF[used] >= LAYER_OF[concern]:
                problems.append(f"{path.relative_to(root)}: {concern} (layer {LAYER_OF[concern]}) includes "
                                f"{used} (layer {LAYER_OF[used]}); only lower layers may be used")
    for line in problems:
        print(line, file=sys.stderr)
    if problems:
        print(f"{len(problems)} include(s) against the layers", file=sys.stderr)
        return 1
    print(f"{len(files)} files, every include goes down the {len(LAYERS)} layers")
    return 0


if __name__ == "__main__":
    sys.exit(main())
