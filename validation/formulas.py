"""The series rows' formulas (strains, p, q, sin phi), written once for every driver.

They are the native runner's (standalone/core/observables.cpp, observe), operation for operation,
so that a driver's row built from the same stresses and sizes carries the same doubles: the ctest
validation_formulas (tests/python/test_validation_formulas.py) checks them against rows of the
native engine. Pure Python on purpose: YADE's interpreter (`yade -x`) and the LIGGGHTS
post-processing use them where the compiled clump2d module may not be importable.

Sign convention as in series.csv: compression positive (stresses in Pa, strains of a shrinking
domain positive)."""
from __future__ import annotations

import math


def principal(sxx: float, syy: float, sxy: float) -> tuple[float, float]:
    """Principal stresses (s1 >= s3) of the 2-D symmetric tensor, Pa."""
    c = 0.5 * (sxx + syy)
    r = math.sqrt(0.25 * (sxx - syy) * (sxx - syy) + sxy * sxy)
    return c + r, c - r


def stress_invariants(sxx: float, syy: float, sxy: float) -> dict:
    """p and q (Pa) and sin_phi = q/p (0 unless p > 0, as the native row: no stress, no angle)."""
    s1, s3 = principal(sxx, syy, sxy)
    p = 0.5 * (s1 + s3)
    q = 0.5 * (s1 - s3)
    return {"p": p, "q": q, "sin_phi": q / p if p > 0.0 else 0.0}


def strains(width: float, height: float, ref_width: float, ref_height: float,
            domain_area: float | None = None) -> dict:
    """Logarithmic strains of the domain from its reference size (m): eps_xx, eps_yy, eps_a (= eps_yy,
    the axial direction is y) and eps_v, the relative change of the domain's area (domain_area, m^2:
    a periodic cell's |det h|; width x height when not given). {} without a positive reference, as
    the native row leaves them at 0 then."""
    if not (ref_width > 0.0 and ref_height > 0.0):
        return {}
    eps_xx = -math.log(width / ref_width)
    eps_yy = -math.log(height / ref_height)
    area = width * height if domain_area is None else domain_area
    ref_area = ref_width * ref_height
    return {"eps_xx": eps_xx, "eps_yy": eps_yy, "eps_a": eps_yy, "eps_v": (area - ref_area) / ref_area}


def cell_size(hxx: float, hxy: float, hyx: float, hyy: float) -> tuple[float, float, float]:
    """A periodic cell's width and height (lengths of its two edge vectors, the columns of h) and
    area |det h|, m and m^2."""
    return math.hypot(hxx, hyx), math.hypot(hxy, hyy), abs(hxx * hyy - hxy * hyx)


def shear_row(sxx: float, syy: float, sxy: float, width: float, height: float, ref: tuple[float, float],
              domain_area: float | None = None) -> dict:
    """The stress and strain columns of one series row: sxx, syy, sxy, p, q, sin_phi and the strains."""
    row = {"sxx": sxx, "syy": syy, "sxy": sxy}
    row.update(stress_invariants(sxx, syy, sxy))
    row.update(strains(width, height, ref[0], ref[1], domain_area))
    return row
