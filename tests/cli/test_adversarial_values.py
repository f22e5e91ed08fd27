"""Values a careless or hostile user gives the granet command: ids past 2^53 and 2^63, CSV files as
spreadsheets write them, threshold lists out of order, NaN, seeds at the top of their range, sizes
without bound, time steps above the stability limit, integers written 1e5, config limits, and
files of the wrong kind. Each is read right or refused with one line naming it (exit status 2),
and nothing already written changes."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr

from granet.cli import main
from granet.io import load_packing, write_metrics, write_packing
from granet.limits import MAX_CBB_TRIALS, MAX_SEED
from granet.network.synthetic import lattice_packing


def snapshot(folder) -> dict[str, bytes | None]:
    """Every entry of ``folder`` (recursively) with its bytes; None for a folder."""
    found = {}
    for root, dirs, files in os.walk(folder):
        for name in dirs:
            found[os.path.relpath(os.path.join(root, name), folder)] = None
        for name in files:
            path = os.path.join(root, name)
            with open(path, "rb") as handle:
                found[os.path.relpath(path, folder)] = handle.read()
    return found


@pytest.fixture
def workdir(tmp_path, monkeypatch):
    """A folder holding an existing output (old.nc) that no refused command may touch."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "old.nc").write_bytes(b"an earlier result")
    return tmp_path


def assert_refused(capsys, workdir, argv, message, code=2):
    """``granet argv`` exits with ``code``, one line on stderr holding ``message``, no traceback,
    and every file of ``workdir`` as it was."""
    before = snapshot(workdir)
    status = main(list(argv))
    err = capsys.readouterr().err
    assert status == code, err
    assert message in err, err
    assert "Traceback" not in err
    assert len(err.strip().splitlines()) == 1, err
    assert snapshot(workdir) == before


class Called(Exception):
    """Raised by a stand-in for the expensive step, carrying what it was given."""


@pytest.fixture
def simulation_inputs(monkeypatch):
    """Stand in for the simulation: the call raises Called with (params, n, seed)."""
    import granet.dem.protocol

    def record(params, n, seed, progress=None):
        raise Called(params, n, seed)

    monkeypatch.setattr(granet.dem.protocol, "simulate_packing", record)


def simulated(argv) -> tuple:
    """(params, n, seed) that ``granet simulate argv`` hands the simulation."""
    with pytest.raises(Called) as called:
        main(list(argv))
    return called.value.args


SIMULATE = ["simulate", "--sample", "A", "-o", "new.nc", "--quiet"]

# --- 1. ids of a CSV import: exact integers, refused past int64 -------------------------------

PARTICLES = "id,x,y,radius\n{a},0.0,0.0,0.5\n{b},1.0,0.0,0.5\n{c},0.5,0.866,0.5\n"


def import_csv(workdir, particles: str, contacts: str, output="new.nc") -> list[str]:
    """Write the two tables (UTF-8, line ends as given) and return the import's arguments."""
    (workdir / "P.csv").write_bytes(particles.encode("utf-8"))
    (workdir / "C.csv").write_bytes(contacts.encode("utf-8"))
    argv = ["import", "--format", "csv", "--particles", "P.csv", "--contacts", "C.csv"]
    return [*argv, "-o", output]


def test_ids_above_2_to_the_53_stay_distinct_and_contacts_find_their_particle(capsys, workdir):
    a, b, c = 2**53, 2**53 + 1, 2**62 + 1  # 2^53 + 1 and 2^62 + 1 are no doubles
    argv = import_csv(
        workdir, PARTICLES.format(a=a, b=b, c=c), f"i,j,normal_force\n{b},{c},1.0\n{a},{c},2.0\n"
    )
    assert main(argv) == 0, capsys.readouterr().err
    packing = load_packing("new.nc")
    assert packing["particle_id"].values.tolist() == [a, b, c]
    ids = packing["particle_id"].values
    pairs = {
        (int(ids[i]), int(ids[j])): float(force)
        for i, j, force in zip(
            packing["contact_i"].values,
            packing["contact_j"].values,
            packing["normal_force"].values,
            strict=True,
        )
    }
    assert pairs == {(b, c): 1.0, (a, c): 2.0}


@pytest.mark.parametrize(
    "particles, contacts, message",
    [
        (
            PARTICLES.format(a=1, b=2, c=2**63),
            "i,j,normal_force\n1,2,1.0\n",
            "P.csv: line 4, column 'id': 9223372036854775808 does not fit in a 64-bit integer",
        ),
        (
            PARTICLES.format(a=1, b=2, c=-(2**63) - 1),
            "i,j,normal_force\n1,2,1.0\n",
            "P.csv: line 4, column 'id': -9223372036854775809 does not fit in a 64-bit integer",
        ),
        (
            PARTICLES.format(a=1, b=2, c=3),
            f"i,j,normal_force\n1,2,1.0\n1,{2**64 + 2},1.0\n",
            "C.csv: line 3, column 'j': 18446744073709551618 does not fit in a 64-bit integer",
        ),
        (
            PARTICLES.format(a=1, b=2, c="1e999999999"),
            "i,j,normal_force\n1,2,1.0\n",
            "P.csv: line 4, column 'id': 1e999999999 does not fit in a 64-bit integer",
        ),
    ],
)
def test_ids_outside_int64_are_refused_naming_column_and_line(
    capsys, workdir, particles, contacts, message
):
    assert_refused(capsys, workdir, import_csv(workdir, particles, contacts), message)


def test_ids_written_as_floats_are_still_read(capsys, workdir):
    argv = import_csv(
        workdir,
        PARTICLES.format(a="1e3", b="2.0", c=" 3 "),
        "i,j,normal_force\n1000,2,1\n3,2e0,1\n",
    )
    assert main(argv) == 0, capsys.readouterr().err
    assert load_packing("new.nc")["particle_id"].values.tolist() == [1000, 2, 3]


# --- 2. CSV as spreadsheets, R and pandas write it ---------------------------------------------

PLAIN_PARTICLES = "id,x,y,radius,wall\n1,0.0,0.0,0.5,0\n2,1.0,0.0,0.5,0\n3,0.5,0.866,0.5,1\n"
PLAIN_CONTACTS = "i,j,normal_force,tangential_force\n1,2,1.5,0.25\n2,3,2.0,-0.5\n"


def quoted(text: str) -> str:
    """Every field in double quotes, as R's write.csv and pandas' QUOTE_ALL write them."""
    return "".join(
        ",".join(f'"{field}"' for field in line.split(",")) + "\n" for line in text.splitlines()
    )


def with_labels(text: str) -> str:
    """A quoted label column holding a comma, and Windows line ends."""
    lines = text.splitlines()
    rows = [f'{line},"grain {k}, bulk"' for k, line in enumerate(lines[1:])]
    return "\r\n".join([lines[0] + ',"label"', *rows]) + "\r\n"


@pytest.mark.parametrize(
    "particles, contacts",
    [
        ("\ufeff" + PLAIN_PARTICLES, "\ufeff" + PLAIN_CONTACTS),  # Excel's "CSV UTF-8"
        (quoted(PLAIN_PARTICLES), quoted(PLAIN_CONTACTS)),  # pandas' QUOTE_ALL
        (  # R's write.csv: the header quoted
            PLAIN_PARTICLES.replace("id,x,y,radius,wall", '"id","x","y","radius","wall"'),
            PLAIN_CONTACTS.replace(
                "i,j,normal_force,tangential_force", '"i","j","normal_force","tangential_force"'
            ),
        ),
        ("\ufeff" + with_labels(quoted(PLAIN_PARTICLES)), quoted(PLAIN_CONTACTS)),
    ],
)
def test_csv_with_a_byte_order_mark_or_quotes_reads_the_same_values(
    capsys, workdir, particles, contacts
):
    assert main(import_csv(workdir, PLAIN_PARTICLES, PLAIN_CONTACTS, "plain.nc")) == 0
    status = main(import_csv(workdir, particles, contacts, "other.nc"))
    assert status == 0, capsys.readouterr().err
    plain, other = load_packing("plain.nc"), load_packing("other.nc")
    names = ["position", "radius", "wall", "contact_i", "contact_j", "normal_force"]
    for name in [*names, "tangential_force", "particle_id"]:
        np.testing.assert_array_equal(other[name].values, plain[name].values)


def test_a_quoted_field_holding_a_comma_is_one_field(capsys, workdir):
    argv = import_csv(workdir, PLAIN_PARTICLES, PLAIN_CONTACTS.replace("1.5", '"1,5"'))
    assert_refused(capsys, workdir, argv, "C.csv: line 2, column 'normal_force': '1,5'")


@pytest.mark.parametrize("line", [2, 3])
def test_a_quote_left_open_is_refused_naming_its_line(capsys, workdir, line):
    rows = PLAIN_CONTACTS.splitlines()
    rows[line - 1] = rows[line - 1].replace("2,", '"2,', 1)  # the csv module would join lines
    argv = import_csv(workdir, PLAIN_PARTICLES, "\n".join(rows) + "\n")
    assert_refused(
        capsys, workdir, argv, f"C.csv: line {line}: a quoted field is not closed on its line"
    )


# --- 3. LAMMPS --local-columns: the wrong column named ------------------------------------------

ATOMS_DUMP = """ITEM: TIMESTEP
100
ITEM: NUMBER OF ATOMS
2
ITEM: BOX BOUNDS ff ff pp
0 6
0 6
-0.5 0.5
ITEM: ATOMS id x y radius
{a} 1.0 3 0.5
{b} 1.9 3 0.5
"""
LOCAL_DUMP = """ITEM: TIMESTEP
100
ITEM: NUMBER OF ENTRIES
1
ITEM: BOX BOUNDS ff ff pp
0 6
0 6
-0.5 0.5
ITEM: ENTRIES c_pa[1] c_pa[2] c_pl[1]
{a} {b} 2.5
"""


def import_lammps(workdir, a=1, b=2, columns=()) -> list[str]:
    (workdir / "atoms.dump").write_text(ATOMS_DUMP.format(a=a, b=b))
    (workdir / "contacts.dump").write_text(LOCAL_DUMP.format(a=a, b=b))
    argv = ["import", "--format", "lammps", "--particles", "atoms.dump"]
    argv += ["--contacts", "contacts.dump", "-o", "new.nc"]
    return argv + (["--local-columns", *map(str, columns)] if columns else [])


@pytest.mark.parametrize(
    "columns, message",
    [
        ((0, 1, 2), "column 0 asked for patom1, the entries have 3 columns, numbered 1 to 3"),
        ((1, -2, 3), "column -2 asked for patom2, the entries have 3 columns"),
        ((1, 2, 7), "column 7 asked for force, the entries have 3 columns"),
        ((1, 2, 3, 4), "column 4 asked for p4, the entries have 3 columns"),
    ],
)
def test_lammps_local_columns_name_the_wrong_column(capsys, workdir, columns, message):
    assert_refused(capsys, workdir, import_lammps(workdir, columns=columns), message)


def test_lammps_ids_above_2_to_the_53_are_exact(capsys, workdir):
    a, b = 2**53 + 1, 2**53 + 3
    assert main(import_lammps(workdir, a, b, (1, 2, 3))) == 0, capsys.readouterr().err
    packing = load_packing("new.nc")
    assert packing["particle_id"].values.tolist() == [a, b]
    assert packing.sizes["contact"] == 1


# --- 4. --thresholds out of order, or with an underscore ---------------------------------------


@pytest.mark.parametrize(
    "text, message",
    [
        ("2,1", "--thresholds '2,1': 1 after 2 is out of order (expected increasing values)"),
        ("0,0.5,0.25,1", "0.25 after 0.5 is out of order"),
        ("0,1,1", "1 after 1 is repeated"),
        ("1_0", "--thresholds '1_0': '1_0' holds an underscore, which float would drop"),
        ("0,1_5", "'1_5' holds an underscore"),
        ("0:3:0_05", "'0_05' holds an underscore"),
    ],
)
def test_threshold_lists_out_of_order_or_with_underscores_are_refused(
    capsys, workdir, text, message
):
    # refused from the text alone: the packing named is not even read
    argv = ["analyze", "missing.nc", "-o", "old.nc", "--thresholds", text]
    assert_refused(capsys, workdir, argv, message)


# --- 5, 11, 12. granet refit: NaN, files of other kinds, an all-NaN table -----------------------


@pytest.fixture
def metrics_file(workdir):
    path = workdir / "m.nc"
    from granet.network import analyze_packing

    write_metrics(analyze_packing(lattice_packing(200, seed=4), [0.0, 1.0]), path)
    return path


@pytest.mark.parametrize("f", ["nan", "inf", "-1"])
def test_refit_refuses_a_threshold_that_is_no_number(capsys, workdir, metrics_file, f):
    argv = ["refit", "m.nc", "--dimension", "mass_dimension", f"--f={f}"]
    assert_refused(capsys, workdir, argv, f"--f {float(f)!r}: expected a threshold f/<F>")


def test_refit_says_what_a_file_of_another_kind_is(capsys, workdir):
    write_packing(lattice_packing(30, seed=0), workdir / "p.nc")
    (workdir / "P.csv").write_text("id,x,y,radius\n1,0,0,0.5\n")
    (workdir / "empty.nc").write_bytes(b"")
    (workdir / "folder").mkdir()
    with open(workdir / "p.nc", "rb") as handle:
        (workdir / "cut.nc").write_bytes(handle.read(200))
    for name, what in [
        ("p.nc", "p.nc: a packing, written by granet simulate or granet import"),
        ("P.csv", "P.csv: a text file (first line 'id,x,y,radius'), not netCDF"),
        ("empty.nc", "empty.nc: an empty file, not netCDF"),
        ("cut.nc", "cut.nc: a truncated or damaged netCDF file"),
        ("folder", "folder: is a directory, not a netCDF file"),
    ]:
        assert_refused(capsys, workdir, ["refit", name], what)
        assert_refused(capsys, workdir, ["refit", name], "granet refit reads the study dataset")


def test_refit_with_every_value_nan_says_so(capsys, workdir, metrics_file):
    argv = ["refit", "m.nc", "--dimension", "mass_dimension", "--range", "1000", "2000"]
    assert_refused(
        capsys, workdir, argv,
        "mass_dimension at f/<F> = 0: every refitted value is NaN over the fit range(s) "
        "1000–2000 (a fit needs 3 usable points; R runs from",
    )  # fmt: skip
    assert capsys.readouterr().out == ""
    # a range with points still prints its table
    assert main(["refit", "m.nc", "--dimension", "mass_dimension", "--range", "2", "8"]) == 0
    assert "| 2–8* |" in capsys.readouterr().out


# --- 6, 7. granet analyze: --cbb-trials bounded, seeds within 2^64 - 1 -------------------------


@pytest.fixture
def analysis_inputs(monkeypatch):
    """Stand in for the analysis: the call raises Called with its options."""
    import granet.network

    def record(packing, thresholds, **options):
        raise Called(options)

    monkeypatch.setattr(granet.network, "analyze_packing", record)


def test_cbb_trials_are_bounded_like_every_size(capsys, workdir, analysis_inputs):
    write_packing(lattice_packing(30, seed=0), workdir / "p.nc")
    argv = ["analyze", "p.nc", "-o", "old.nc", "--thresholds", "0,1"]
    assert_refused(
        capsys, workdir, [*argv, "--cbb-trials", "100000000"],
        f"--cbb-trials = 100000000 is above the limit {MAX_CBB_TRIALS} (raise it with "
        "--max-cbb-trials",
    )  # fmt: skip
    # the knob raises the limit: the same count then reaches the analysis
    with pytest.raises(Called) as called:
        main([*argv, "--cbb-trials", "100000000", "--max-cbb-trials", "1e8"])
    assert called.value.args[0]["cbb_trials"] == 100_000_000


def test_an_analysis_seed_whose_coverings_pass_2_to_the_64_is_refused(capsys, workdir):
    write_packing(lattice_packing(30, seed=0), workdir / "p.nc")
    argv = ["analyze", "p.nc", "-o", "old.nc", "--thresholds", "0,1"]
    assert_refused(
        capsys, workdir, [*argv, "--seed", str(MAX_SEED)],
        f"--seed = {MAX_SEED}: seeds {MAX_SEED} to {MAX_SEED + 8} would be drawn for the box "
        f"coverings, past the largest seed 2^64 - 1; use --seed <= {MAX_SEED - 8}",
    )  # fmt: skip
    assert_refused(
        capsys, workdir, [*argv, "--seed", str(MAX_SEED - 20), "--cbb-trials", "30"],
        f"use --seed <= {MAX_SEED - 29}",
    )  # fmt: skip
    # one run hands every seed to one compiled kernel, signed or unsigned 64-bit
    assert_refused(
        capsys, workdir, [*argv, "--seed", str(2**63 - 3)],
        f"across 2^63, where the compiled kernels go from signed to unsigned 64-bit seeds; use "
        f"--seed <= {2**63 - 9} or --seed >= {2**63}",
    )  # fmt: skip


@pytest.mark.parametrize("seed", [2**63 - 9, MAX_SEED - 8])
def test_the_largest_analysis_seeds_that_fit_run(workdir, seed):
    """The seeds on either side of 2^63 run through the compiled kernels (each in a process of its
    own, as granet analyze is: the kernel takes the type of the first seed it is given)."""
    write_packing(lattice_packing(30, seed=0), workdir / "p.nc")
    argv = ["analyze", "p.nc", "-o", "m.nc", "--thresholds", "0,1", "--seed", str(seed)]
    done = subprocess.run(
        [sys.executable, "-m", "granet", *argv], capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stderr
    assert int(xr.open_dataset(workdir / "m.nc").attrs["option_seed"]) == seed


@pytest.mark.slow
def test_a_simulation_seed_at_the_top_of_the_range_runs(capsys, workdir):
    argv = ["simulate", "--sample", "A", "--n", "16", "--seed", str(MAX_SEED), "-o", "p.nc"]
    assert main([*argv, "--quiet"]) == 0, capsys.readouterr().err
    assert int(load_packing("p.nc").attrs["seed"]) == MAX_SEED


# --- 8. an unstable time step is bad input -----------------------------------------------------


@pytest.mark.parametrize("cell", ["square", "circle", "periodic"])
def test_a_time_step_above_the_stability_limit_is_bad_input(
    capsys, workdir, simulation_inputs, cell
):
    argv = ["simulate", "--sample", "A", "-o", "old.nc", "--quiet", "--n", "16", "--seed", "0"]
    argv += ["--set", "time_step=1"]
    assert_refused(
        capsys, workdir, [*argv, "--set", f"cell={cell}"],
        "parameter 'time_step' = 1.0 for sample A at N = 16: time step 1 is above the stability "
        "limit",
    )  # fmt: skip
    # the default time step still reaches the simulation
    params, _, _ = simulated([*SIMULATE, "--n", "16", "--seed", "0", "--set", f"cell={cell}"])
    assert params.time_step == 1e-4


# --- 9. integers written 1e5, on every path ----------------------------------------------------


def test_integers_written_with_an_exponent_are_numbers(workdir, simulation_inputs):
    params, n, seed = simulated(
        [*SIMULATE, "--n", "2e1", "--seed", "1e5", "--set", "max_steps=1e5"]
        + ["--set", "check_interval=2.5e1", "--max-grains", "1e6"]
    )
    assert (params.max_steps, params.check_interval, n, seed) == (100_000, 25, 20, 100_000)
    assert all(type(v) is int for v in (params.max_steps, params.check_interval, n, seed))


def test_integers_in_a_config_written_with_an_exponent_are_numbers(workdir, simulation_inputs):
    (workdir / "c.yaml").write_text(
        "dem: {max_steps: 1e5}\n"
        "preset: fast\n"
        "presets:\n"
        "  paper: {}\n"
        "  fast: {overrides: {check_interval: 4e1}, samples: {C: {max_steps: 3e5}}}\n"
        "samples: {A: {check_interval: 2e1}, C: {friction: 0.25}}\n"
    )
    base = [*SIMULATE, "--n", "16", "--seed", "0", "--config", "c.yaml"]
    params, _, _ = simulated(base)
    assert (params.max_steps, params.check_interval) == (100_000, 20)
    params, _, _ = simulated([*base[:2], "C", *base[3:]])
    assert (params.max_steps, params.check_interval, params.friction) == (300_000, 40, 0.25)


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--set", "max_steps=1.5e0"], "parameter 'max_steps' must be an integer, got '1.5e0'"),
        (["--set", "check_interval=2.5"], "parameter 'check_interval' must be an integer, got 2.5"),
        (["--n", "1.5", "--seed", "0"], "--n must be an integer, got '1.5'"),
        (["--n", "ten", "--seed", "0"], "--n must be an integer, got 'ten'"),
        (["--n", "16", "--seed", "1.5e0"], "--seed must be an integer, got '1.5e0'"),
        (["--n", "16", "--seed", "1e30"], "--seed must be an integer from 0 to 2^64 - 1"),
        (["--max-grains", "1e3.5"], "--max-grains must be an integer, got '1e3.5'"),
    ],
)
def test_integers_that_are_not_whole_numbers_are_refused(
    capsys, workdir, simulation_inputs, extra, message
):
    sizes = [] if "--n" in extra else ["--n", "16", "--seed", "0"]
    argv = ["simulate", "--sample", "A", "-o", "old.nc", "--quiet", *sizes, *extra]
    assert_refused(capsys, workdir, argv, message)


def test_analysis_integers_written_with_an_exponent_are_numbers(workdir, analysis_inputs):
    write_packing(lattice_packing(30, seed=0), workdir / "p.nc")
    with pytest.raises(Called) as called:
        main(["analyze", "p.nc", "-o", "m.nc", "--seed", "1e5", "--cbb-trials", "2e0"])
    assert (called.value.args[0]["seed"], called.value.args[0]["cbb_trials"]) == (100_000, 2)


# --- 10. granet simulate --config honours limits: ----------------------------------------------

LIMITED_CONFIG = "samples: {{A: {{}}}}\npresets: {{paper: {{}}}}\nlimits: {{max_grains: {limit}}}\n"


def test_simulate_honours_the_config_limits(capsys, workdir, simulation_inputs):
    (workdir / "small.yaml").write_text(LIMITED_CONFIG.format(limit=10))
    argv = ["simulate", "--sample", "A", "-o", "old.nc", "--quiet", "--n", "16", "--seed", "0"]
    argv += ["--config", "small.yaml"]
    assert_refused(
        capsys, workdir, argv,
        "--n = 16 is above the limit 10 (raise it with --max-grains or limits.max_grains of "
        "--config small.yaml",
    )  # fmt: skip
    # the command line's --max-grains is the user's explicit raise
    _, n, _ = simulated([*SIMULATE, "--n", "16", "--seed", "0", "--config", "small.yaml"] + [
        "--max-grains", "16",
    ])  # fmt: skip
    assert n == 16
    # a config that raises the limit lets a size above the default through
    (workdir / "big.yaml").write_text(LIMITED_CONFIG.format(limit=10**7))
    _, n, _ = simulated([*SIMULATE, "--n", "2000000", "--seed", "0", "--config", "big.yaml"])
    assert n == 2_000_000
    (workdir / "bad.yaml").write_text(LIMITED_CONFIG.format(limit="many"))
    assert_refused(
        capsys, workdir, [*argv[:-1], "bad.yaml"],
        "limits.max_grains: expected an integer >= 1, got 'many'",
    )  # fmt: skip


def test_a_config_limit_written_with_an_exponent_is_a_number(capsys, workdir, simulation_inputs):
    (workdir / "c.yaml").write_text(LIMITED_CONFIG.format(limit="1e1"))
    argv = ["simulate", "--sample", "A", "-o", "old.nc", "--quiet", "--n", "16", "--seed", "0"]
    assert_refused(capsys, workdir, [*argv, "--config", "c.yaml"], "above the limit 10 ")


@pytest.mark.parametrize(
    "given, value",
    [
        ("100000", 100_000),
        ("1e5", 100_000),
        ("2.5E3", 2500),
        (" 7 ", 7),
        ("1_000", 1000),  # as int() reads it, so that no count accepted before is refused
        (str(MAX_SEED), MAX_SEED),  # exact: no float in between
        ("1.8446744073709551615e19", MAX_SEED),
        (4.0, 4),
        (12, 12),
    ],
)
def test_integer_value_reads_whole_numbers_exactly(given, value):
    from granet.limits import integer_value

    read = integer_value(given, "--n")
    assert read == value and type(read) is int


@pytest.mark.parametrize(
    "given, message",
    [
        ("1.5e0", "--n must be an integer, got '1.5e0'"),
        ("1e-3", "--n must be an integer, got '1e-3'"),
        ("nan", "--n must be an integer, got 'nan'"),
        ("inf", "--n must be an integer, got 'inf'"),
        (2.5, "--n must be an integer, got 2.5"),
        (True, "--n must be an integer, got True"),
        (None, "--n must be an integer, got None"),
        ("1e999999999", "--n = '1e999999999' is far above any count or seed granet accepts"),
    ],
)
def test_integer_value_refuses_what_is_no_whole_number(given, message):
    from granet.limits import integer_value

    with pytest.raises(ValueError) as info:
        integer_value(given, "--n")
    assert str(info.value) == message
