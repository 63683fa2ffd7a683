"""Reliability (issue 13, the parts done): the results lock, name clashes, a results set published
whole, signals, exit codes, argument checks, file modes."""

import json
import os
import shutil
import signal
import subprocess
import sys
import time

import pytest

import generator as hs
from conftest import ROOT, edit
from generator import cli
from generator.errors import HemospiceError, InputError
from generator.io import files
from generator.model import data
from generator.model.model import Model
from simulators import require_ngspice


def test_lock_never_follows_a_symbolic_link(tmp_path):
    victim = tmp_path / "precious.txt"
    victim.write_text("keep me")
    folder = tmp_path / "results"
    folder.mkdir()
    (folder / ".lock").symlink_to(victim)
    with pytest.raises(HemospiceError, match=r"\.lock is a symbolic link: refusing to follow it"):
        with files.locked(folder):
            pass
    assert victim.read_text() == "keep me"


def test_written_files_follow_the_umask(tmp_path):
    old = os.umask(0o022)
    try:
        files.atomic_write_text(tmp_path / "a.txt", "x")
    finally:
        os.umask(old)
    assert (tmp_path / "a.txt").stat().st_mode & 0o777 == 0o644


@pytest.mark.parametrize("name,clash", [("pulm_veins", "pulm_veins"), ("veins", "veins_1"), ("arterioles", "arterioles"),
                                        ("aortic_root", "aortic_root")])
def test_vessel_named_like_the_circuit_is_refused(data_copy, name, clash):
    edit(data_copy / "topology.csv", "r_radial,r_brachial,r_radial,", f"{name},r_brachial,r_radial,")
    with pytest.raises(InputError) as e:
        data.load(data_copy)
    assert f"vessel name clashes with the circuit's own '{clash}'" in str(e.value)
    assert f"(value '{name}')" in str(e.value)


def test_jobs_and_values_checked_by_the_command_line(capsys):
    for argv in (["sweep", "x.toml", "--parameter", "a", "--values", "1", "--jobs", "0"],
                 ["sweep", "x.toml", "--parameter", "a", "--values", "1", "--jobs", "-3"],
                 ["simulate", "--timeout", "nan"]):
        with pytest.raises(SystemExit) as e:
            cli.main(argv)
        assert e.value.code == 2
    err = capsys.readouterr().err
    assert "must be 1 or more, got 0" in err and "must be a positive finite number, got 'nan'" in err


def test_parameter2_needs_values2(capsys):
    path = ROOT / "scenarios" / "carotid_stenosis_70.toml"
    assert cli.main(["sweep", str(path), "--parameter", "stenosis.0.area_reduction_percent", "--values", "50",
                     "--parameter2", "stenosis.0.length_fraction"]) == 2
    assert "--parameter2 and --values2 go together" in capsys.readouterr().err


def test_a_bug_is_one_line_and_a_kept_traceback(monkeypatch, capsys):
    def broken(args):
        raise ValueError("something nobody expected")

    from generator.cli import parser

    monkeypatch.setattr(parser, "cmd_elements", broken)  # the parser's command of "elements"
    assert cli.main(["elements"]) == 3
    err = capsys.readouterr().err
    assert err.startswith("hemospice: internal error (a bug, please report it): ValueError: something nobody expected")
    log = err.rsplit("traceback kept in ", 1)[1].strip()
    assert "Traceback" in open(log).read()
    os.unlink(log)


@pytest.mark.simulator
def test_results_set_is_one_run_whole(tmp_path):
    require_ngspice()
    sol = hs.simulate(hs.Model.default())
    out = tmp_path / "r"
    sol.save(out)
    assert (out / "pressure_path.png").exists()
    sol.save(out, figures=False)  # no figures this time: the old ones must go
    assert not list(out.glob("*.png"))
    manifest = (out / "MANIFEST.txt").read_text()
    listed = {line.split()[-1] for line in manifest.split("files (SHA-256):\n", 1)[1].splitlines()}
    assert listed == {"summary.json", "waveforms.csv", "deck.cir", "ngspice.log"}
    # a folder where a file should go: refused before anything moves
    before = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}
    (out / "pressure_path.png").mkdir()
    with pytest.raises(HemospiceError, match="is not a plain file"):
        sol.save(out)
    assert {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()} == before
    assert not list(out.glob(".run-*"))


@pytest.mark.simulator
def test_not_steady_exits_4(tmp_path, monkeypatch, capsys):
    from generator.simulation import steady

    require_ngspice()
    monkeypatch.setattr(steady, "PRESSURE_TOL_MMHG", 0.0)  # never steady
    assert cli.main(["simulate", "--no-figures", "--results", str(tmp_path / "r")]) == 4
    assert "the periodic steady state was not reached" in capsys.readouterr().err
    assert json.loads((tmp_path / "r" / "summary.json").read_text())["steady_state"] is False


def _ngspice_runs(marker: str) -> list[str]:
    out = subprocess.run(["ps", "-ww", "-eo", "args"], capture_output=True, text=True).stdout.splitlines()
    return [line for line in out if line.startswith("ngspice") or "/ngspice " in line if marker in line]


@pytest.mark.simulator
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGHUP])
def test_a_signal_stops_simulate_cleanly(tmp_path, sig):
    require_ngspice()
    out = tmp_path / "results"
    env = dict(os.environ, TMPDIR=str(tmp_path))  # the run's private folders, where this test can see them
    proc = subprocess.Popen([sys.executable, "-m", "generator", "simulate", "--model", "physiological",
                             "--results", str(out)], cwd=ROOT, env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 30
    while not _ngspice_runs(str(tmp_path)) and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.05)
    assert proc.poll() is None, "simulate ended before the test could signal it"
    proc.send_signal(sig)
    code = proc.wait(timeout=30)
    assert code == 128 + sig, proc.stderr.read()
    assert f"stopped by signal {int(sig)}" in proc.stderr.read()
    time.sleep(0.2)
    assert _ngspice_runs(str(tmp_path)) == []  # no ngspice left running
    assert not [p for p in tmp_path.rglob("*") if p.name.startswith(("hemospice-", ".run-"))]
    assert not out.exists() or not any(out.iterdir())


def test_a_data_path_that_is_a_device_or_a_fifo_is_refused_unread(data_copy, tmp_path):
    fifo = tmp_path / "fifo.csv"
    os.mkfifo(fifo)
    for path in ("/dev/zero", str(fifo)):
        with pytest.raises(InputError, match=r"cannot read the file: not a regular file"):
            data.load(data_copy, vessels=path)  # returns at once: nothing is read from it


def test_a_misspelt_optional_column_is_refused(data_copy):
    edit(data_copy / "vessels.csv", "paper_r_kohm", "paper_r_kohms")
    with pytest.raises(InputError, match=r"unknown column 'paper_r_kohms' \(did you mean 'paper_r_kohm'\?\)"):
        data.load(data_copy)


@pytest.mark.parametrize("text,message", [
    ('name = "x"\nsites = "asc_aorta"\n', "'sites' must be a list of names"),
    ('name = "x"\n[stiffening]\nfactor = 2\nvessels = "asc_aorta"\n', "'vessels' must be a list of names"),
    ('name = "x"\n[model]\nvalve_set = ["x"]\n', "'valve_set' must be a name in quotes"),
    ('name = "x"\n[model]\ncompartments = 2.5\n', "'compartments' must be a whole number"),
    ('name = "x"\n[[model]]\nconvention = "paper"\n', "[model] is one table"),
])
def test_scenario_fields_of_the_wrong_shape_refused_before_running(tmp_path, text, message):
    from generator.model import scenario

    f = tmp_path / "s.toml"
    f.write_text(text)
    with pytest.raises(InputError) as e:
        scenario.load(f, data.load())
    assert message in str(e.value)


def test_compare_on_a_folder_or_a_device(tmp_path, capsys):
    assert cli.main(["compare", str(tmp_path)]) == 2
    assert "a folder, not a scenario file" in capsys.readouterr().err
    assert cli.main(["compare", "/dev/zero"]) == 2
    assert "not a scenario file" in capsys.readouterr().err


@pytest.mark.parametrize("content", ['[1, 2]', '{"convention": "paper"}', '{"aorta_systolic_mmhg": "x"}'])
def test_summarise_and_plot_on_a_tampered_results_folder(tmp_path, capsys, content):
    (tmp_path / "summary.json").write_text(content)
    (tmp_path / "waveforms.csv").write_text("time_s,pressure:x\n0,1\n1\n")
    assert cli.main(["summarise", "--results", str(tmp_path)]) == 2
    assert cli.main(["plot", "--results", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and "internal error" not in err


def test_the_largest_compartment_count_generates(tmp_path):
    """--compartments 1000 (36 000 compartments) asked for 86.9 GiB with a dense initial-state
    solve; sparse, it generates (measured: 1.7 s, 178 MB resident; README)."""
    out = tmp_path / "big.cir"
    assert cli.main(["generate", "--compartments", "1000", "-o", str(out)]) == 0
    assert out.read_text().count("\nL_thoracic_aorta_") == 1000


def test_physical_ranges(data_copy):
    import generator as hs

    edit(data_copy / "vessels.csv", "thoracic_aorta,2,Thoracic Aorta,3.59701,18.5,0.124,1.07003,0.4,",
         "thoracic_aorta,2,Thoracic Aorta,3.59701,18.5,0.124,1.07003,1e-30,")
    with pytest.raises(InputError, match=r"'youngs_modulus_mpa': out of range \(value '1e-30' MPa\); allowed: a finite "
                                         r"number ≥ 0.01 and ≤ 50 MPa"):
        data.load(data_copy)
    with pytest.raises(InputError, match=r"'radius_cm' out of range \(value '1e\+150' cm\)"):
        hs.Model.default().with_vessel("thoracic_aorta", radius_cm=1e150)


@pytest.mark.simulator
def test_ctrl_c_stops_a_sweep_and_its_workers(tmp_path):
    require_ngspice()
    env = dict(os.environ, TMPDIR=str(tmp_path))
    values = ",".join(str(v) for v in range(0, 90, 3))  # 30 points
    proc = subprocess.Popen([sys.executable, "-m", "generator", "sweep", str(ROOT / "scenarios" / "carotid_stenosis_70.toml"),
                             "--parameter", "stenosis.0.area_reduction_percent", "--values", values, "--jobs", "2",
                             "--results", str(tmp_path / "sweep")], cwd=ROOT, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while not _ngspice_runs(str(tmp_path)) and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.05)
    assert proc.poll() is None, "the sweep ended before the test could interrupt it"
    proc.send_signal(signal.SIGINT)
    assert proc.wait(timeout=60) == 130, proc.stderr.read()
    time.sleep(0.3)
    assert _ngspice_runs(str(tmp_path)) == []  # the workers' ngspice runs are gone too
    assert not (tmp_path / "sweep" / "sweep.csv").exists()  # stopped, not finished


def test_output_never_replaces_a_device_or_fifo(tmp_path, capsys):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    assert cli.main(["generate", "-o", str(fifo)]) == 2  # as root, -o /dev/null replaced the device
    assert "it exists and is not a plain file" in capsys.readouterr().err
    import stat

    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)


def test_sweep_arguments_that_make_no_sense(capsys):
    path = str(ROOT / "scenarios" / "carotid_stenosis_70.toml")
    p = "stenosis.0.area_reduction_percent"
    assert cli.main(["sweep", path, "--parameter", p, "--values", "10", "--jobs", "100000"]) == 2
    assert "worker count out of range (value '100000'); allowed: 1 to 64" in capsys.readouterr().err
    assert cli.main(["sweep", path, "--parameter", p, "--values", "10,20", "--parameter2", p, "--values2", "30"]) == 2
    assert "the two sweep parameters are the same" in capsys.readouterr().err
    assert cli.main(["generate", "-o", "/tmp/x.cir", "--compartments-for", "r_femoral=3",
                     "--compartments-for", "r_femoral=9"]) == 2
    assert "a vessel given twice (value 'r_femoral')" in capsys.readouterr().err


def test_api_changes_keep_the_data_files_ranges():
    model = hs.Model.default()
    for kw in (dict(r_pa_s_per_ml=1e300), dict(c_ml_per_pa=1e-300), dict(l_pa_s2_per_ml=1e300)):
        with pytest.raises(InputError, match="out of range"):
            model.with_block("arterioles", **kw)
    with pytest.raises(InputError, match=r"'leak_resistance_pa_s_per_ml' out of range"):
        model.with_valve_regurgitation("mitral", 1e-300)
    with pytest.raises(InputError, match=r"'length_fraction' out of range"):
        model.with_stenosis("thoracic_aorta", 50, length_fraction=1e-300)
    with pytest.raises(InputError, match="an empty list of vessels"):
        model.with_stiffening(2, vessels=[])


def test_scenario_empty_vessel_list_refused(tmp_path):
    from generator.model import scenario

    f = tmp_path / "s.toml"
    f.write_text('name = "x"\n[stiffening]\nfactor = 2\nvessels = []\n')
    with pytest.raises(InputError, match="'vessels' is an empty list"):
        scenario.load(f, data.load())


def test_bed_named_like_a_compartment_refused(tmp_path):
    data_dir = tmp_path / "data"
    shutil.copytree(ROOT / "data", data_dir)
    edit(data_dir / "physiological" / "beds.csv", "r_int_carotid_bed,r_int_carotid,", "asc_aorta_1,r_int_carotid,")
    with pytest.raises(InputError, match=r"beds.csv, column 'bed': bed name clashes with 'asc_aorta_1'"):
        hs.Model.load(data_dir, overlay=data_dir / "physiological", convention="consistent")


@pytest.mark.simulator
def test_plot_and_summarise_refuse_an_edited_results_set(tmp_path, capsys):
    require_ngspice()
    out = tmp_path / "r"
    assert cli.main(["simulate", "--results", str(out)]) == 0
    assert cli.main(["plot", "--results", str(out)]) == 0  # redrawn: the manifest is rewritten to match
    assert cli.main(["summarise", "--results", str(out)]) == 0
    text = (out / "waveforms.csv").read_text().splitlines()
    text[5] = ",".join(["nan"] * len(text[5].split(",")))
    (out / "waveforms.csv").write_text("\n".join(text) + "\n")
    capsys.readouterr()
    assert cli.main(["plot", "--results", str(out)]) == 2
    assert cli.main(["summarise", "--results", str(out)]) == 2
    assert capsys.readouterr().err.count("was changed after the run that wrote it") == 2


def test_the_first_signal_decides():
    """A second SIGTERM or SIGHUP during the clean-up does not interrupt it (nor change the exit code)."""
    old = {s: signal.getsignal(s) for s in (signal.SIGTERM, signal.SIGHUP)}
    try:
        with pytest.raises(cli.Terminated) as e:
            cli._terminate(signal.SIGHUP, None)
        assert e.value.signum == signal.SIGHUP
        assert signal.getsignal(signal.SIGTERM) == signal.SIG_IGN and signal.getsignal(signal.SIGHUP) == signal.SIG_IGN
    finally:
        for s, h in old.items():
            signal.signal(s, h)


def test_expectation_metrics_checked_before_anything_runs(tmp_path, capsys):
    """A misspelt [[expect]] metric was an InputError only after both simulations ran; now every
    one is refused first, with its line and the likely path (no simulator starts: unmarked test)."""
    f = tmp_path / "s.toml"
    f.write_text('name = "x"\n[[stenosis]]\nvessel = "r_int_carotid"\narea_reduction_percent = 70\n'
                 '[[expect]]\nmetric = "vessels.r_int_carotid.mean_flow_mls"\nchange = "decrease"\n'
                 '[[expect]]\nmetric = "valves"\nchange = "decrease"\n'
                 '[[expect]]\nmetric = "vessels.r_int_carotid.mean_flow_ml_s"\nchange = "decrease"\n')
    assert cli.main(["compare", str(f), "--results", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "2 problems in the input" in err
    assert (f"{f}, line 6, column 'metric': [[expect]] 'metric' is no number of summary.json for the paper model "
            "(did you mean 'vessels.r_int_carotid.mean_flow_ml_s'?)") in err
    assert f"{f}, line 9, column 'metric'" in err and "(value 'valves')" in err
    assert not (tmp_path / "out").exists()


def test_metric_paths_of_the_physiological_model_know_its_beds():
    from generator.simulation.solution import metric_paths

    paper, physio = metric_paths(Model.default()), metric_paths(Model.physiological())
    assert "bed_flow_share_percent.trunk_1_bed" in physio and "bed_flow_share_percent.trunk_1_bed" not in paper
    assert "aortic_input_impedance.zc_mmhg_s_per_ml" in physio and "aortic_input_impedance.zc_mmhg_s_per_ml" not in paper
    assert {"aorta_systolic_mmhg", "vessels.r_femoral.mean_mmhg", "valves.aortic.regurgitant_fraction",
            "incisura.depth_mmhg", "lv_ejection_fraction"} <= paper & physio
    assert "valves" not in paper and "vessels.r_femoral.node" not in paper  # a table, a name: no numbers


def test_summarise_refuses_a_hand_made_folder(tmp_path, capsys):
    """A folder with a summary.json but no MANIFEST.txt is no results set: --json printed it."""
    (tmp_path / "summary.json").write_text('{"aorta_systolic_mmhg": 120}')
    assert cli.main(["summarise", "--json", "--results", str(tmp_path)]) == 2
    assert f"{tmp_path} holds no MANIFEST.txt: not a results set written by 'hemospice simulate'" in capsys.readouterr().err
    (tmp_path / "MANIFEST.txt").write_text("files (SHA-256):\n")
    assert cli.main(["summarise", "--json", "--results", str(tmp_path)]) == 2
    assert "does not list summary.json" in capsys.readouterr().err
    assert cli.main(["summarise", "--results", str(tmp_path / "nothing")]) == 2
    assert "summary.json: run 'hemospice simulate' first" in capsys.readouterr().err


def test_a_broken_periodic_state_file_is_refused_with_its_row(data_copy):
    """data/periodic_state/*.csv is data like any other: a wrong unit, a name that is no
    capacitor, inductor or node, a value out of range are refused, every one, with row and column."""
    f = data_copy / "periodic_state" / "paper.csv"
    lines = f.read_text().splitlines()
    i = next(k for k, line in enumerate(lines) if line.startswith("L_"))
    lines[i] = lines[i].rsplit(",", 1)[0] + ",V"
    lines[1] = "R_asc_aorta_1," + lines[1].split(",", 1)[1]
    lines[2] = lines[2].split(",")[0] + ",1e9,V"
    f.write_text("\n".join(lines) + "\n")
    with pytest.raises(InputError) as e:
        data.load(data_copy)
    msg = str(e.value)
    assert f"{f}, row {i}, column 'unit': wrong unit for this element (value 'V'); allowed: A" in msg
    assert f"{f}, row 1, column 'element': not a capacitor, inductor or node of a netlist (value 'R_asc_aorta_1')" in msg
    assert f"{f}, row 2, column 'ic': out of range (value '1e9')" in msg


def test_without_stored_states_the_model_starts_from_the_mean_flow(data_copy):
    from generator.netlist import assemble

    shutil.rmtree(data_copy / "periodic_state")
    _, layout = assemble.build(Model.load(data_copy))
    assert layout.start == "mean-flow"
    _, layout = assemble.build(Model.load(data_copy, convention="paper"), start={})
    assert layout.start == "mean-flow"
    _, layout = assemble.build(Model.default())
    assert layout.start == "known"
