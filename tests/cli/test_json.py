"""Every command's --json: numbers or null, never NaN/Infinity tokens nor "inf" strings;
an infinity is null with its sign beside it (KEY_infinite)."""

import json
import math

import pytest
from conftest import EXAMPLES, run_cli, write

from graspnb.cli import _json_safe

SPATIAL = (EXAMPLES / "ellipsoid_six_flat.toml").read_text()


def strict(text):
    def refuse(name):
        raise AssertionError(f"{name} in JSON")
    return json.loads(text, parse_constant=refuse)


def walk(value, where=""):
    """Every value that is a string standing for a number that is not finite."""
    if isinstance(value, dict):
        return [bad for k, v in value.items() for bad in walk(v, f"{where}.{k}")]
    if isinstance(value, list):
        return [bad for i, v in enumerate(value) for bad in walk(v, f"{where}[{i}]")]
    if isinstance(value, str) and value.strip().lower() in ("nan", "inf", "-inf", "+inf",
                                                            "infinity", "-infinity"):
        return [f"{where} = {value!r}"]
    return []


def rigid_spatial():
    return SPATIAL.replace("stiffness = 30.0", "stiffness = inf", 1)


CASES = {
    "table1 rigid": ("table1", "--k", "inf", "30", "30"),
    "table1 tiny springs": ("table1", "--k", "1e-310", "1e-310", "1e-310"),
    "threshold tiny springs": ("threshold", "ffp", "--k", "1e-310", "1e-310", "1e-310"),
    "threshold rigid": ("threshold", "ffp", "--k", "inf", "30", "inf"),
    "analyze planar": ("analyze", EXAMPLES / "fig1_ffp_r50.toml"),
    "analyze planar rigid": ("analyze", EXAMPLES / "fig1_ffp_rigid_r70.toml"),
    "analyze planar critical": ("analyze", EXAMPLES / "fig1_ffp_r50.toml", "--critical",
                                "contact.3.finger_radius"),
    "analyze planar no change": ("analyze", EXAMPLES / "fig1_ffp_r50.toml", "--critical",
                                 "contact.3.stiffness"),
    "analyze planar simulate": ("analyze", EXAMPLES / "fig6_pinch_pointed.toml",
                                "--simulate"),
    "analyze planar simulate rigid": ("analyze", EXAMPLES / "fig1_ffp_rigid_r70.toml",
                                      "--simulate"),
    "analyze spatial": ("analyze", EXAMPLES / "ellipsoid_six_flat.toml"),
    "analyze spatial critical": ("analyze", EXAMPLES / "ellipsoid_six_flat.toml",
                                 "--critical", "contact.1.finger_radius"),
    "analyze spatial out of plane": ("analyze", EXAMPLES / "fig1_ffp_spatial_r70.toml"),
    "balance": ("balance", EXAMPLES / "fig1_ffp_r50.toml"),
    "survey": ("survey", "--samples", "300", "--workers", "1"),
    "survey paired": ("survey", "--paired", "--samples", "60", "--workers", "1",
                      "--tip-radii", "2"),
}


@pytest.mark.slow
@pytest.mark.parametrize("case", CASES)
def test_every_command_prints_strict_json(case):
    out = run_cli(*CASES[case], "--json")
    assert out.returncode in (0, 1), out.stderr
    data = strict(out.stdout)
    assert walk(data) == []


def test_spatial_rigid_contacts_pad_eigenvalues_with_null_not_nan(tmp_path):
    """Found: the spatial JSON padded the eigenvalues of the motions that rigid contacts
    remove with the string "nan". One eigenvalue per degree of freedom, as in the plane."""
    out = run_cli("analyze", write(tmp_path, rigid_spatial()), "--json")
    data = strict(out.stdout)
    assert walk(data) == [] and data["dof"] == 5
    assert len(data["eigenvalues"]) == 5 and None not in data["eigenvalues"]


def test_an_infinity_says_its_sign_beside_it():
    """The rule of every --json (the book's manual, *JSON*): null for a number that is not finite,
    and KEY_infinite with +1 / -1 where it was infinite."""
    data = _json_safe({"bracket": [-math.inf, math.inf], "margin": math.inf, "x": math.nan,
                       "set": [[1.0, math.inf], [2.0, 3.0]], "rows": [{"r": -math.inf}]})
    assert data == {"bracket": [None, None], "bracket_infinite": [-1, 1],
                    "margin": None, "margin_infinite": 1, "x": None,
                    "set": [[1.0, None], [2.0, 3.0]], "set_infinite": [[0, 1], [0, 0]],
                    "rows": [{"r": None, "r_infinite": -1}]}
    json.dumps(data, allow_nan=False)
