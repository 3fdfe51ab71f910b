"""Bad input raises ValueError naming the parameter, with the command line's message (the text it prints after
`error: `); files that cannot be read raise OSError."""

import numpy as np
import pytest

import grancasimir as gc


def cli_message(cli, *args):
    done = cli(*args, check=False)
    assert done.returncode == 2, done.stderr
    # After any `warning:` lines; a message may span several lines (a TOML parser's excerpt).
    start = done.stderr.index("error: ")
    return done.stderr[start + len("error: "):].rstrip("\n")


@pytest.mark.parametrize(
    "call, cli_args, words",
    [
        (lambda: gc.StatePoint(1.2), ["state", "--phi", "1.2"], ["`--phi` = 1.2", "0.9069"]),
        (lambda: gc.state(0.5, 0.0), ["state", "--phi", "0.5", "--alpha", "0"], ["`--alpha` = 0", "0 < alpha <= 1"]),
        (lambda: gc.state(0.5, temperature=-1.0), ["state", "--phi", "0.5", "--temperature", "-1"],
         ["`--temperature` = -1"]),
        (lambda: gc.structure(0.66, 0.8, [0.1, -2.0]), ["structure", "--phi", "0.66", "--k", "0.1,-2"],
         ["`--k` = -2", "1e-9 <= k <= 1e6"]),
        (lambda: gc.forces(gc.Configuration.from_toml("data/configs/reference.toml"), phi=0.95),
         ["force", "data/configs/reference.toml", "--phi", "0.95"], ["`--phi` = 0.95"]),
        (lambda: gc.Simulation(tau=-5.0), ["md", "--tau=-5", "--out", "/nonexistent/never"],
         ["parameter `--tau` = -5 is out of range"]),
        (lambda: gc.Simulation(phi=0.3, intervals=0), ["md", "--phi", "0.3", "--intervals", "0", "--out",
                                                      "/nonexistent/never"], ["`--intervals` = 0"]),
        (lambda: gc.force_field(None, 0.24, test_radius=-1.0), ["field", "--phi", "0.24", "--test-radius=-1"],
         ["`--test-radius` = -1"]),
        (lambda: gc.phase_slice(tolerance=0.0), ["phase", "--tolerance", "0"], ["`--tolerance` = 0"]),
        (lambda: gc.phase_slice("phi-d", d_range=(30.0, 190.0), grid=(3, 3)),
         ["phase", "--plane", "phi-d", "--d-range", "30,190", "--grid", "3x3"], ["`--d-range` = 190", "[2R + 2"]),
        (lambda: gc.phase_slice(fixed="alpha=0.8"), ["phase", "--fixed", "alpha=0.8"], ["`fixed`", "fixes `d`"]),
        (lambda: gc.nonadditivity(gc.Configuration.from_toml("data/configs/triple-x.toml"), "Z"),
         ["nonadditivity", "data/configs/triple-x.toml", "--target", "Z"], ["--target Z", "A, B, C"]),
    ],
)
def test_library_errors_carry_the_cli_message(cli, call, cli_args, words):
    with pytest.raises(ValueError) as raised:
        call()
    message = str(raised.value)
    for w in words:
        assert w in message, message
    assert message == cli_message(cli, *cli_args)


def test_geometry_errors_name_the_intruders():
    with pytest.raises(ValueError, match="intruders A and B overlap"):
        gc.Configuration(100.0, [(40.0, 50.0, 10.0), (55.0, 50.0, 10.0)])
    with pytest.raises(ValueError, match=r"parameter `intruder A x` = 120 is out of range"):
        gc.Configuration(100.0, [(120.0, 50.0, 10.0)])
    with pytest.raises(ValueError, match="`box_side` = -3"):
        gc.Configuration(-3.0, [])
    with pytest.raises(ValueError, match="`intruders`: item 0"):
        gc.Configuration(100.0, [(1.0, 2.0)])
    with pytest.raises(ValueError, match="the field needs at least one fixed intruder"):
        gc.force_field(gc.Configuration(100.0, []), 0.3, 0.8)
    with pytest.raises(ValueError, match="the pair force F_AB needs exactly two intruders"):
        gc.pair_force(gc.Configuration.from_toml("data/configs/square.toml"))


def test_enum_and_grid_arguments_name_the_parameter():
    with pytest.raises(ValueError, match=r"`geometry`: `diagonal` is not one of normal, frames, axis"):
        gc.Model(geometry="diagonal")
    with pytest.raises(ValueError, match="`model`: `tiny-k`"):
        gc.forces(gc.Configuration.reference_pair(), 0.5, 0.8, model=gc.Model(model="tiny-k"))
    with pytest.raises(ValueError, match="`plane`"):
        gc.phase_slice("phi-beta")
    with pytest.raises(ValueError, match="`grid`: `1x5`: need at least 2 nodes"):
        gc.phase_slice(grid=(1, 5))
    with pytest.raises(ValueError, match="`grid`: `-4x5`"):
        gc.force_field(grid=(-4, 5))
    with pytest.raises(ValueError, match="`phi-range`: `0.5,0.2`: the range must be increasing"):
        gc.phase_slice(phi_range=(0.5, 0.2))
    with pytest.raises(ValueError, match="`range`: .*need x0 < x1"):
        gc.force_field(window=(50.0, 40.0, 0.0, 10.0))
    with pytest.raises(ValueError, match="`schedule`"):
        gc.Simulation(schedule="sometimes")
    with pytest.raises(ValueError, match="`sonine`"):
        gc.phase_slice(model=gc.Model(sonine=True))


def test_missing_values_and_files():
    pair = gc.Configuration.reference_pair()
    with pytest.raises(ValueError, match="no packing fraction given"):
        gc.forces(pair)
    with pytest.raises(FileNotFoundError, match="no-such-file.toml"):
        gc.Configuration.from_toml("no-such-file.toml")
    with pytest.raises(ValueError, match="no wavenumbers given"):
        gc.structure(0.5, 0.8, np.array([]))


def test_config_file_errors_name_the_key(tmp_path, cli):
    bad = tmp_path / "bad.toml"
    bad.write_text("phi = 0.5\nalpah = 0.8\nbox_side = 100.0\n")
    with pytest.raises(ValueError, match="alpah") as raised:
        gc.Configuration.from_toml(bad)
    assert str(raised.value) == cli_message(cli, "force", bad)
    empty = tmp_path / "empty.toml"
    empty.write_text("phi = 0.5\nalpha = 0.8\nbox_side = 100.0\n")
    with pytest.raises(ValueError, match="no `\\[\\[intruder\\]\\]` tables") as raised:
        gc.Configuration.from_toml(empty)
    assert str(raised.value) == cli_message(cli, "force", empty)
