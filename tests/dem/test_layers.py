"""The engine's imports point down: granet.dem never loads granet.io, and granet.io takes the
geometry from granet.dem.geometry without loading the compiled engine."""

import subprocess
import sys


def _loaded_after(code: str) -> set[str]:
    script = f"import sys; {code}; print(' '.join(sorted(sys.modules)))"
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, check=True
    )
    return set(done.stdout.split())


def test_the_engine_does_not_load_granet_io():
    loaded = _loaded_after("import granet.dem.protocol, granet.dem.periodic, granet.dem.walls")
    assert "granet.dem.protocol" in loaded
    assert "granet.io" not in loaded


def test_granet_io_takes_the_geometry_without_the_compiled_engine():
    loaded = _loaded_after("import granet.io")
    assert "granet.dem.geometry" in loaded and "granet.provenance" in loaded
    assert "numba" not in loaded and "granet.dem.integrate" not in loaded


def test_granet_io_offers_the_names_it_used_to_hold():
    import granet.io
    from granet.dem.geometry import minimum_image
    from granet.provenance import git_commit

    assert granet.io.minimum_image is minimum_image
    assert granet.io.git_commit is git_commit
