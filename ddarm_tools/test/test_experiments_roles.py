"""Row roles (config/thesis_roles.yaml): declared for every seed row, judged by role, bad files refused."""
import math

import pytest
import yaml

from ddarm_tools.design.arms import tools_config_dir
from ddarm_tools.design.seeds import Comparison, SeedValue, load_seed_values
from ddarm_tools.experiments.definition import ExperimentError
from ddarm_tools.experiments.reproduce import build_table, seed_file, table_7_ii_checks
from ddarm_tools.experiments.roles import ROLES_FILE, Acceptance, RowRole, ThesisRow, load_roles

ACCEPT = Acceptance(fit_pct=10, validation_pct=20, db=6)


def _row(unit: str, seed: float, ours: float, role: str, at_most=None) -> ThesisRow:
    value = SeedValue("x", "q", unit, seed, 1, "YT")
    return ThesisRow(Comparison(value, ours, ""), RowRole(role, "d", at_most), ACCEPT)


def test_every_seed_row_has_a_declared_role():
    seeds = load_seed_values(seed_file())
    roles, acceptance = load_roles(tools_config_dir() / ROLES_FILE, [s.id for s in seeds])
    assert set(roles) == {s.id for s in seeds}
    assert acceptance == ACCEPT, "the issue's targets: fit ±10 %, validation ±20 %, coupling ±6 dB"
    bandwidths = [r for k, r in roles.items() if k.startswith("yt.bw.")]
    assert len(bandwidths) == 3 and all(r.role == "validation" for r in bandwidths), "never fits"


def test_verdicts_follow_the_role():
    assert _row("ms", 82, 89, "fit").verdict == "within ±10 %"
    assert _row("ms", 82, 91, "fit").verdict == "outside ±10 %"
    assert _row("ms", 82, 91, "validation").verdict == "within ±20 %"
    # dB rows: a difference in dB, whatever the role (-31 dB against -36.5 is 18 % but 5.5 dB)
    row = _row("dB", -31, -36.5, "fit")
    assert row.verdict == "within ±6 dB" and row.error_text == "-5.5 dB" and math.isnan(row.error_db) is False
    assert _row("dB", -31, -37.5, "validation").verdict == "outside ±6 dB"
    assert _row("dB", -31, -29.0, "envelope", at_most=-30).verdict == "misses ≤ -30 dB"
    assert _row("%", 6, 0.5, "design_target", at_most=2).verdict == "meets ≤ 2 %"
    assert _row("%", 6, 0.5, "seed_inconsistent").met is None


def test_table_7_ii_checks_count_the_envelope_and_the_trend():
    seeds = {s.id: s.seed_value for s in load_seed_values(seed_file())}
    # the thesis's own rows meet both: every row <= -30 dB, every 5 Hz row above its 0.5 Hz row
    assert table_7_ii_checks(seeds, -30.0) == {"envelope": (14, 14), "trend": (7, 7)}
    flipped = {"yt.t72.m2m1.95.0p5hz": -40.0, "yt.t72.m2m1.95.5hz": -50.0, "yt.t72.m2base.95.0p5hz": -20.0}
    assert table_7_ii_checks(flipped, -30.0) == {"envelope": (2, 3), "trend": (0, 1)}


def test_the_table_shows_roles_and_the_table_7_ii_checks(tmp_path):
    ours = {"yt.t72.m2m1.95.0p5hz": -58.0, "yt.t72.m2m1.95.5hz": -95.0,
            "yt.t72.m2m1.95.0p5hz.unbalanced": -37.0, "yt.t72.m2m1.95.5hz.unbalanced": -40.0}
    rows, _ = build_table(ours, {}, tmp_path)
    by_id = {r.seed.id: r for r in rows}
    assert by_id["yt.t72.m2m1.95.0p5hz"].verdict == "outside ±6 dB"      # -58 against -48: 10 dB
    assert by_id["yt.coupling.worst"].verdict == "meets ≤ -30 dB"
    text = (tmp_path / "thesis.md").read_text()
    assert "| coupling motor 2 → motor 1, 95°, 0.5 Hz | dB | -48 | -58 | -10.0 dB | fit | outside ±6 dB |" in text
    assert "| ours (this table's arm) | 2 of 2 | 0 of 1 |" in text
    assert "| unbalanced | 2 of 2 | 0 of 1 |" in text


def _write(tmp_path, data) -> object:
    path = tmp_path / "roles.yaml"
    path.write_text(yaml.safe_dump(data, allow_unicode=True))
    return path


@pytest.mark.parametrize("change, message", [
    (lambda d: d["rows"].pop("a"), "no role declared for a"),
    (lambda d: d["rows"].update(zz={"role": "fit", "determines": "x"}), "rows.zz: no such seed row"),
    (lambda d: d["rows"]["a"].update(role="tuned"), "role 'tuned' is not one of"),
    (lambda d: d["rows"]["a"].update(at_most=3), "at_most is required for, and only for"),
    (lambda d: d["rows"]["b"].pop("at_most"), "at_most is required for, and only for"),
    (lambda d: d["rows"]["b"].update(at_most=float("nan")), "must be a finite number"),
    (lambda d: d["acceptance"].update(db=float("inf")), "must be a finite number"),
    (lambda d: d["acceptance"].update(fit_pct=-1), "bands must be > 0"),
    (lambda d: d["acceptance"].pop("db"), "expected exactly fit_pct, validation_pct, db"),
    (lambda d: d["rows"]["a"].update(determines=""), "determines must be a non-empty string"),
    (lambda d: d.pop("acceptance"), "expected exactly the keys"),
])
def test_a_bad_roles_file_is_refused_naming_it(tmp_path, change, message):
    data = {"acceptance": {"fit_pct": 10, "validation_pct": 20, "db": 6},
            "rows": {"a": {"role": "fit", "determines": "x"},
                     "b": {"role": "envelope", "determines": "y", "at_most": -30}}}
    change(data)
    path = _write(tmp_path, data)
    with pytest.raises(ExperimentError, match=message) as info:
        load_roles(path, ["a", "b"])
    assert str(path) in str(info.value)


def test_a_roles_file_that_is_not_yaml_is_refused(tmp_path):
    path = tmp_path / "roles.yaml"
    path.write_text("rows: [unclosed")
    with pytest.raises(ExperimentError, match="cannot read the row roles"):
        load_roles(path, ["a"])
