"""What the scripts run under YADE share: their JSON configuration and the packing file they read.

YADE runs its own Python (no poregas), so a script finds this module beside it::

    import os, sys
    sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))
    from _yade_common import read_config, read_xyzr

(under ``yade -x script.py config.json`` ``sys.argv[0]`` is the script, ``__file__`` is YADE's own).
Plain Python, no YADE import: the functions also run outside YADE.
"""

import json


def read_config(path, defaults=None):
    """The JSON configuration at ``path`` with ``defaults`` filled in for keys it lacks."""
    with open(path) as fh:
        cfg = json.load(fh)
    for k, v in (defaults or {}).items():
        cfg.setdefault(k, v)
    return cfg


def read_xyzr(path):
    """``(spheres, box)`` of an .xyzr file (:func:`poregas.packing.write_packing`): ``spheres`` a list of
    ``(x, y, z, r)``, ``box`` the three lengths of its ``# box:`` line or None (other ``#`` lines are comments).

    Exits (SystemExit naming the file and line) on a line without 4 columns or a file without spheres. O(n).
    """
    box = None
    spheres = []
    with open(path) as fh:
        for k, line in enumerate(fh, 1):
            text = line.strip()
            if text.startswith("# box:"):
                box = [float(v) for v in text[len("# box:"):].split()]
                continue
            if not text or text.startswith("#"):
                continue
            cols = text.split()
            if len(cols) != 4:
                raise SystemExit(f"{path}:{k}: need 4 columns x y z r (3D spheres), got {len(cols)}")
            spheres.append(tuple(map(float, cols)))
    if not spheres:
        raise SystemExit(f"{path}: no spheres")
    return spheres, box
