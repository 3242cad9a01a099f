"""The clump2d Python module (python/python_module.cpp) for the validation drivers, found in one place.

Search order: $CLUMP2D_PYTHON, the first build*/python directory of this repository holding the
compiled module, then an installed module (cmake --install puts it on Debian's dist-packages path).
The drivers take the result schema from it (series_columns, series_units, shear_metrics: the same
functions the native runner writes with), so no driver keeps its own copy."""
from __future__ import annotations

import importlib.machinery
import importlib.util
import os
import sys

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def module_dir() -> str | None:
    """The directory holding the compiled module (None: rely on an installed module)."""
    if os.environ.get("CLUMP2D_PYTHON"):
        return os.environ["CLUMP2D_PYTHON"]
    for d in sorted(os.listdir(REPO)):
        p = os.path.join(REPO, d, "python")
        if d.startswith("build") and os.path.isdir(p) and any(
                f.startswith("clump2d.") and f.endswith(".so") for f in os.listdir(p)):
            return p
    return None


def _load_from(d: str):
    """The module file in d loaded as `clump2d`, without putting d on sys.path (nothing else of d is
    importable by accident); None when d holds no module this interpreter can load."""
    for suffix in importlib.machinery.EXTENSION_SUFFIXES:
        path = os.path.join(d, "clump2d" + suffix)
        if os.path.isfile(path):
            spec = importlib.util.spec_from_file_location("clump2d", path)
            module = importlib.util.module_from_spec(spec)
            sys.modules["clump2d"] = module
            try:
                spec.loader.exec_module(module)
            except BaseException:
                del sys.modules["clump2d"]
                raise
            return module
    return None


def import_clump2d():
    """The clump2d module: once loaded, the same object (sys.modules), so `import clump2d` after this
    call finds it too."""
    if "clump2d" in sys.modules:
        return sys.modules["clump2d"]
    d = module_dir()
    try:
        module = _load_from(d) if d else None
        if module is None:
            import clump2d as module
    except ImportError as e:
        raise SystemExit("the clump2d Python module was not found (%s); build it (target clump2d_py), install it, "
                         "or set CLUMP2D_PYTHON to its directory" % e)
    return module


def shear_metrics(rows: list[dict]) -> dict:
    """summary.json's shear keys from series rows (dicts with stage, eps_a, eps_v, sin_phi; rows whose
    sin_phi is not a number are left out), computed by the native runner's function; {} without shear."""
    import math
    ok = []
    for r in rows:
        try:
            vals = [float(r[k]) for k in ("eps_a", "eps_v", "sin_phi")]
        except (TypeError, ValueError):
            continue
        if all(math.isfinite(v) for v in vals):
            ok.append((str(r["stage"]), vals))
    m = import_clump2d().shear_metrics([s for s, _ in ok], [v[0] for _, v in ok], [v[1] for _, v in ok],
                                       [v[2] for _, v in ok])
    return m or {}


def mark_lateral_stress(summary: dict, mean_rel_error, max_rel_error) -> dict:
    """A driver's summary after its shear: when the servo's mean |s_lateral/sigma3 - 1| is above the
    native tolerance, "valid": False and the native runner's reason appended to invalid_reasons (a
    run that lost sigma3 is not a constant-sigma3 result, whichever engine ran it). No error record
    (None): left as it is."""
    if mean_rel_error is None:
        return summary
    why = import_clump2d().lateral_stress_reason(float(mean_rel_error), float(max_rel_error or mean_rel_error))
    if why:
        summary["valid"] = False
        summary["invalid_reasons"] = list(summary.get("invalid_reasons") or []) + [why]
    return summary


def shear_results(rows: list[dict]) -> dict:
    """shear_metrics, and, when its peak is one sample's spike, "valid": False with the reason the
    native runner gives in invalid_reasons (a driver's summary then flags it as a native one does)."""
    m = shear_metrics(rows)
    if m:
        why = import_clump2d().peak_spike_reason(m)
        if why:
            m = {**m, "valid": False, "invalid_reasons": [why]}
    return m

