"""granet gather: block files into the study dataset from the command line."""

from __future__ import annotations

import xarray as xr
import yaml

from granet.cli import main
from granet.testing.study import small_config, write_blocks


def test_granet_gather_command(tmp_path):
    config = small_config()
    paths = write_blocks(config, tmp_path / "blocks")
    (tmp_path / "config.yaml").write_text(yaml.safe_dump(config))
    output = tmp_path / "dataset.nc"
    args = [
        "gather",
        *map(str, paths),
        "-o",
        str(output),
        "--config",
        str(tmp_path / "config.yaml"),
    ]
    assert main(args) == 0
    with xr.open_dataset(output) as ds:
        assert ds.attrs["granet_kind"] == "granet-study"
        assert ds.sizes["seed"] == 3
    # a block missing from the config's design: an error naming the problem, no output written
    output.unlink()
    assert (
        main(
            ["gather", str(paths[0]), "-o", str(output), "--config", str(tmp_path / "config.yaml")]
        )
        == 2
    )
    assert not output.exists()
