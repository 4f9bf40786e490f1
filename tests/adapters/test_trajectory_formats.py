"""The table of trajectory formats: a format added from outside the package (here, in this
file: one reader and one entry) is read by ``read_trajectory`` and ``ingest`` like the
shipped ones, by name and by ``auto``."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from map_setup import write_map_setup

from mrscore.adapters.ingest import IngestOptions, ingest
from mrscore.adapters.poses import FileFormat, ReadOptions, make_trajectory
from mrscore.adapters.trajectory_formats import (
    TRAJECTORY_FORMATS,
    detect_format,
    format_names,
    read_trajectory,
)
from mrscore.errors import AdapterError
from mrscore.maps.grid import OccupancyGrid
from mrscore.spec.loader import load_setup
from mrscore.trajectories.trajectory import Trajectory


def read_semicolons(path: Path, options: ReadOptions) -> Trajectory:
    """A toy format: ``t;x;y;yaw`` a line."""
    rows = [line.split(";") for line in path.read_text().splitlines() if line.strip()]
    for number, row in enumerate(rows, 1):
        if len(row) != 4:
            raise AdapterError(f"{path}:{number}: a semicolon line has 4 fields, found {len(row)}")
    t, x, y, yaw = np.array(rows, dtype=np.float64).T
    return make_trajectory(
        path,
        t,
        x,
        y,
        yaw,
        first_line=1,
        source=options.source,
        allow_unsorted=options.allow_unsorted,
    )


SEMICOLONS = FileFormat(
    read=read_semicolons, suffixes=(".semi",), sniff=lambda head: head.count(b";") >= 3
)


@pytest.fixture()
def semicolons(request: pytest.FixtureRequest) -> None:
    TRAJECTORY_FORMATS.register("semicolons", SEMICOLONS)
    request.addfinalizer(lambda: TRAJECTORY_FORMATS.unregister("semicolons"))


def test_a_new_format_is_read_by_name_suffix_and_content(tmp_path: Path, semicolons: None) -> None:
    text = "0;1;2;0.5\n1;1.5;2;0.25\n"
    by_suffix = tmp_path / "robot_0.semi"
    by_content = tmp_path / "robot_0.log"
    by_suffix.write_text(text)
    by_content.write_text(text)
    assert detect_format(by_suffix) == "semicolons"
    assert detect_format(by_content) == "semicolons"
    for tr in (
        read_trajectory(by_suffix),
        read_trajectory(by_content),
        read_trajectory(by_content, "semicolons", source="estimate"),
    ):
        np.testing.assert_array_equal(tr.t_s, [0.0, 1.0])
        np.testing.assert_array_equal(tr.xy_m, [[1.0, 2.0], [1.5, 2.0]])
        np.testing.assert_array_equal(tr.yaw_rad, [0.5, 0.25])
    assert "semicolons" in format_names()
    (tmp_path / "bad.semi").write_text("0;1;2;0\n1;2\n")
    with pytest.raises(AdapterError, match=r"bad\.semi:2: a semicolon line has 4 fields, found 2"):
        read_trajectory(tmp_path / "bad.semi")


def test_a_new_format_through_ingest(tmp_path: Path, semicolons: None) -> None:
    room = np.zeros((10, 10), np.int8)
    room[0, :] = room[-1, :] = room[:, 0] = room[:, -1] = 100
    setup = load_setup(
        write_map_setup(
            tmp_path, "test/room-v1", OccupancyGrid(room, 1.0, (0.0, 0.0, 0.0)), [(2.5, 2.5)], {}
        )
    )
    path = tmp_path / "r.txt"  # a name no format claims: the format is given
    path.write_text("".join(f"{t};2.5;{2.5 + t};0\n" for t in range(1, 5)))
    run = ingest(
        setup,
        trajectories=[("robot_0", path)],
        options=IngestOptions(trajectory_format="semicolons", trajectory_source="ground_truth"),
    )
    tr = run.trajectories["robot_0"]["ground_truth"]
    np.testing.assert_array_equal(tr.t_s, [0.0, 1.0, 2.0, 3.0])  # from the first stamp, 1 s
    np.testing.assert_array_equal(tr.xy_m[:, 1], [3.5, 4.5, 5.5, 6.5])
    assert run.meta.notes["time_origin_s"] == 1.0


def test_unknown_format_names_the_registered_ones(tmp_path: Path) -> None:
    path = tmp_path / "r.tum"
    path.write_text("1 0 0 0 0 0 0 1\n")
    with pytest.raises(
        AdapterError,
        match=r"format = 'gpx': unknown .*; use auto, tum, kitti, euroc, csv or "
        r"parquet$",
    ):
        read_trajectory(path, "gpx")


@pytest.mark.parametrize(
    ("name", "text", "want"),
    [
        ("a.tum", "1,2\n", "tum"),  # the suffix decides alone
        ("a.kitti", "", "kitti"),
        ("a.pq", "", "parquet"),
        ("data.csv", "#timestamp [ns],x\n1,2\n", "euroc"),  # a shared suffix: the sniffs
        ("a.csv", "t,x,y,yaw\n", "csv"),
        ("a.csv", "1 2 3 4\n", "csv"),  # no sniff takes it: the last format of the suffix
        ("a.txt", "# h\n1 2 3 4 5 6 7 8\n", "tum"),  # no suffix: the first line's fields
        ("a.txt", "1 2 3 4 5 6 7 8 9 10 11 12\n", "kitti"),
        ("a.txt", "1,2,3,4,5,6,7,8\n", "csv"),
        ("gt.txt", "#timestamp [ns],x\n1,2\n", "euroc"),  # nanosecond stamps, not seconds
    ],
)
def test_auto_detection_of_the_shipped_formats(
    tmp_path: Path, name: str, text: str, want: str
) -> None:
    path = tmp_path / name
    path.write_text(text)
    assert detect_format(path) == want
