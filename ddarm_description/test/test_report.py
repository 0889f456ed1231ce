import json
import subprocess
import sys

import pytest

from ddarm_description.report import main


def test_report_text(capsys):
    assert main(["mit_3dof"]) == 0
    out = capsys.readouterr().out
    assert "linkage mass 15.000 kg" in out and "motor bl35" in out and "(6.5) ratio 2.000000" in out


def test_report_json_and_urdf(tmp_path, capsys):
    urdf = tmp_path / "arm.urdf"
    assert main(["mit_3dof_unbalanced", "--json", "--urdf", str(urdf), "--samples", "50"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["name"] == "mit_3dof_unbalanced" and abs(report["decoupling"]["c23_kg_m2"]) > 0.1
    assert urdf.read_text().startswith("<?xml") and "<loop_joint" in urdf.read_text()


def test_report_unknown_arm_is_a_clear_error(capsys):
    assert main(["nosucharm"]) == 2
    err = capsys.readouterr().err
    assert "unknown arm 'nosucharm'" in err and "Traceback" not in err


def test_report_bad_arguments():
    with pytest.raises(SystemExit):
        main(["mit_3dof", "kd_type1", "--urdf", "x.urdf"])
    with pytest.raises(SystemExit):
        main(["mit_3dof", "--samples", "0"])


def test_report_runs_as_module():
    proc = subprocess.run([sys.executable, "-m", "ddarm_description.report", "kd_type2", "--samples", "20"],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0 and "kd_type2" in proc.stdout
