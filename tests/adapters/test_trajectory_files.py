"""Trajectory files: round trips, format rules and their messages, property tests."""

from __future__ import annotations

import math
import re
import warnings
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mrscore.adapters import _scan, tum_file
from mrscore.adapters.trajectory_files import (
    AdapterWarning,
    detect_format,
    read_csv,
    read_euroc,
    read_kitti,
    read_parquet,
    read_trajectory,
    read_tum,
    write_csv,
    write_parquet,
    write_tum,
)
from mrscore.errors import AdapterError
from mrscore.trajectories.trajectory import Trajectory


def _traj(n: int = 50, seed: int = 3) -> Trajectory:
    rng = np.random.default_rng(seed)
    t = 1_305_031_102.175304 + np.cumsum(rng.uniform(0.01, 0.2, n))
    xy = np.cumsum(rng.normal(size=(n, 2)), axis=0)
    yaw = rng.uniform(-math.pi + 1e-6, math.pi, n)
    return Trajectory(t_s=t, xy_m=xy, yaw_rad=yaw, source="estimate")


def _same(a: Trajectory, b: Trajectory, exact: bool = True) -> None:
    if exact:
        np.testing.assert_array_equal(a.t_s, b.t_s)
        np.testing.assert_array_equal(a.xy_m, b.xy_m)
    else:
        np.testing.assert_allclose(a.t_s, b.t_s, rtol=0, atol=1e-6)
        np.testing.assert_allclose(a.xy_m, b.xy_m, rtol=0, atol=1e-9)
    dyaw = np.angle(np.exp(1j * (a.yaw_rad - b.yaw_rad)))
    assert np.abs(dyaw).max() < 1e-12


def test_tum_round_trip(tmp_path: Path, reader: str) -> None:
    tr = _traj()
    path = tmp_path / "poses.tum"
    write_tum(tr, path)
    back = read_tum(path, source="estimate")
    _same(tr, back)
    assert back.source == "estimate"


def test_tum_reads_comments_blanks_tabs_and_yaw(tmp_path: Path, reader: str) -> None:
    path = tmp_path / "p.txt"
    q = (0.0, 0.0, math.sin(0.3), math.cos(0.3))  # yaw 0.6 rad
    path.write_text(
        "# timestamp tx ty tz qx qy qz qw\n\n"
        f"1.0\t2.0 3.0 0.0 {q[0]} {q[1]} {q[2]} {q[3]}  # trailing comment\n"
        f"  2.5 2.5 3.0 0.1 {q[0]} {q[1]} {q[2]} {q[3]}\r\n"
    )
    tr = read_trajectory(path)
    assert detect_format(path) == "tum"
    np.testing.assert_array_equal(tr.t_s, [1.0, 2.5])
    np.testing.assert_array_equal(tr.xy_m, [[2.0, 3.0], [2.5, 3.0]])
    np.testing.assert_allclose(tr.yaw_rad, [0.6, 0.6], atol=1e-12)


def test_tum_many_digits_and_exponents(tmp_path: Path, reader: str) -> None:
    path = tmp_path / "p.tum"
    path.write_text(
        "1403636579.758555392 1.5e-3 -2E2 0 0 0 0 1\n"
        "1403636580.000000001 0.30000000000000004 12345678901234567890 0 0 0 0 1\n"
    )
    tr = read_tum(path)
    assert tr.t_s[0] == pytest.approx(1403636579.758555392, abs=1e-6)
    assert tr.xy_m[0, 0] == 1.5e-3 and tr.xy_m[0, 1] == -200.0
    assert tr.xy_m[1, 0] == 0.30000000000000004
    assert tr.xy_m[1, 1] == 1.2345678901234567e19


TUM_ERRORS = [
    (
        "1 2 3 4 5 6 7 8\n" * 16 + "17 2 3 4 5 6 7\n",
        r"poses\.tum:17: a TUM line has 8 numbers \(timestamp tx ty tz qx qy qz qw\), found 7$",
    ),
    ("1 2 3 4 5 6 7 8 9\n", r"poses\.tum:1: a TUM line has 8 numbers .*, found 9$"),
    ("1 2 3 4 5 6 7 8\n2 2 3 4 x 6 7 8\n", r"poses\.tum:2: 'x' is not a number; a TUM line"),
    ("1 2 3 4 5 6 7 8\n2 nan 3 4 0 0 0 1\n", r"poses\.tum:2: the pose has a NaN or infinite"),
    ("1 inf 3 4 0 0 0 1\n", r"poses\.tum:1: the pose has a NaN or infinite"),
    (
        "2 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n",
        r"poses\.tum:2: time stamp 1\.0 does not come after 2\.0",
    ),
    (
        "1 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n",
        r"poses\.tum:2: time stamp 1\.0 does not come after",
    ),
    ("", r"poses\.tum: holds no poses; a TUM line has 8 numbers"),
    ("# only a comment\n\n", r"poses\.tum: holds no poses"),
    ("1 0 0 0 0 0 0 0\n", r"poses\.tum:1: the quaternion qx qy qz qw is all zeros"),
]


@pytest.fixture(params=["small", "pyarrow"])
def reader(request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch) -> str:
    """Each way a TUM file is read: as a small file, and as a large one (offered to pyarrow's
    CSV reader first)."""
    if request.param != "small":
        monkeypatch.setattr(_scan, "ARROW_AFTER_BYTES", 0)
    return str(request.param)


@pytest.mark.parametrize(("text", "message"), TUM_ERRORS)
def test_tum_errors_are_one_line(tmp_path: Path, text: str, message: str, reader: str) -> None:
    path = tmp_path / "poses.tum"
    path.write_text(text)
    with pytest.raises(AdapterError) as info:
        read_tum(path)
    text_of = str(info.value)
    assert "\n" not in text_of
    assert re.search(message, text_of), text_of


def test_tum_allow_unsorted_sorts_and_drops_repeats(tmp_path: Path, reader: str) -> None:
    path = tmp_path / "p.tum"
    path.write_text("2 2 0 0 0 0 0 1\n1 1 0 0 0 0 0 1\n2 9 0 0 0 0 0 1\n3 3 0 0 0 0 0 1\n")
    tr = read_tum(path, allow_unsorted=True)
    np.testing.assert_array_equal(tr.t_s, [1, 2, 3])
    np.testing.assert_array_equal(tr.xy_m[:, 0], [1, 2, 3])  # the first pose of stamp 2 kept


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(AdapterError, match=r"nope\.tum: no such file"):
        read_tum(tmp_path / "nope.tum")


def test_far_from_planar_warns(tmp_path: Path, reader: str) -> None:
    path = tmp_path / "p.tum"
    tilt = math.radians(40)  # rotation about x
    path.write_text(f"1 0 0 0 {math.sin(tilt / 2)} 0 0 {math.cos(tilt / 2)}\n2 1 0 5 0 0 0 1\n")
    with pytest.warns(AdapterWarning) as record:
        read_tum(path)
    text = " ".join(str(w.message) for w in record)
    assert "z spans 5.00 m" in text and "tilt up to 40.0 deg" in text


def test_planar_does_not_warn(tmp_path: Path, reader: str) -> None:
    path = tmp_path / "p.tum"
    write_tum(_traj(), path)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        read_tum(path)


def test_kitti_with_rate_and_times_file(tmp_path: Path) -> None:
    rows = []
    for i, yaw in enumerate([0.0, 0.5, -1.0]):
        c, s = math.cos(yaw), math.sin(yaw)
        rows.append(f"{c} {-s} 0 {i * 1.5} {s} {c} 0 {i * 0.5} 0 0 1 0")
    path = tmp_path / "00.txt"
    path.write_text("\n".join(rows) + "\n")
    tr = read_kitti(path, rate_hz=10.0)
    np.testing.assert_allclose(tr.t_s, [0.0, 0.1, 0.2])
    np.testing.assert_allclose(tr.xy_m, [[0, 0], [1.5, 0.5], [3.0, 1.0]])
    np.testing.assert_allclose(tr.yaw_rad, [0.0, 0.5, -1.0], atol=1e-12)
    times = tmp_path / "times.txt"
    times.write_text("0.0\n0.103\n0.207\n")
    tr = read_kitti(path, timestamps=times)
    np.testing.assert_allclose(tr.t_s, [0.0, 0.103, 0.207])
    assert detect_format(path) == "kitti"


def test_kitti_errors(tmp_path: Path) -> None:
    path = tmp_path / "00.txt"
    path.write_text("1 0 0 0 0 1 0 0 0 0 1\n")
    with pytest.raises(AdapterError, match=r"00\.txt:1: a KITTI line has 12 numbers .*found 11"):
        read_kitti(path, rate_hz=10)
    path.write_text("1 0 0 0 0 1 0 0 0 0 1 0\n")
    with pytest.raises(AdapterError, match="give either a times file or a rate"):
        read_kitti(path)
    with pytest.raises(AdapterError, match="1 poses but 2 time stamps"):
        read_kitti(path, timestamps=[0.0, 1.0])


def test_euroc(tmp_path: Path) -> None:
    path = tmp_path / "data.csv"
    path.write_text(
        "#timestamp [ns],p_RS_R_x [m],p_RS_R_y [m],p_RS_R_z [m],q_RS_w [],q_RS_x [],q_RS_y [],"
        "q_RS_z [],v_RS_R_x [m s^-1]\n"
        "1403636579758555392,4.688319,-1.786938,0.783338,1,0,0,0,0.1\n"
        f"1403636579763555584,4.7,-1.7,0.78,{math.cos(0.25)},0,0,{math.sin(0.25)},0.1\n"
    )
    assert detect_format(path) == "euroc"
    tr = read_euroc(path)
    assert tr.t_s[1] - tr.t_s[0] == pytest.approx(0.005000192, abs=1e-6)
    np.testing.assert_allclose(tr.xy_m[0], [4.688319, -1.786938])
    np.testing.assert_allclose(tr.yaw_rad, [0.0, 0.5], atol=1e-12)
    path.write_text("#timestamp,x\n1,2,3\n")
    with pytest.raises(
        AdapterError, match=r"data\.csv:2: an EuRoC ground-truth line has at least 8"
    ):
        read_euroc(path)


def test_csv_round_trip_and_header_detection(tmp_path: Path) -> None:
    tr = _traj()
    path = tmp_path / "r.csv"
    write_csv(tr, path)
    _same(tr, read_csv(path))
    _same(tr, read_trajectory(path))
    plain = tmp_path / "plain.csv"
    plain.write_text("0,1,2,0.5\n1,2,3,0.25\n")
    got = read_csv(plain)
    np.testing.assert_array_equal(got.yaw_rad, [0.5, 0.25])


def test_csv_named_columns_quaternion_and_units(tmp_path: Path) -> None:
    path = tmp_path / "r.csv"
    cols = {"t": "stamp_ms", "x": "px", "y": "py", "qx": 5, "qy": 5, "qz": "qz", "qw": "qw"}
    path.write_text(
        "stamp_ms,px,py,qz,qw,zero\n"
        f"1000,1,2,{math.sin(0.1)},{math.cos(0.1)},0\n"
        f"2000,3,4,{math.sin(0.2)},{math.cos(0.2)},0\n"
    )
    tr = read_csv(path, columns=cols, time_unit="ms")
    np.testing.assert_allclose(tr.t_s, [1.0, 2.0])
    np.testing.assert_allclose(tr.yaw_rad, [0.2, 0.4], atol=1e-12)


def test_csv_errors(tmp_path: Path) -> None:
    path = tmp_path / "r.csv"
    path.write_text("t,x,y,yaw\n0,1,2,0\n1,2\n")
    with pytest.raises(
        AdapterError, match=r"r\.csv:3: a line of this CSV file has 4 fields .*found 2"
    ):
        read_csv(path)
    path.write_text("time,a,b\n0,1,2\n")
    with pytest.raises(AdapterError, match=r"r\.csv: columns: cannot find x, y, yaw"):
        read_csv(path)
    path.write_text("t,x,y,yaw\n0,1,2,0\n")
    with pytest.raises(AdapterError, match=r"r\.csv: columns\.x: column 'px' is not in the header"):
        read_csv(path, columns={"t": "t", "x": "px", "y": "y", "yaw": "yaw"})
    with pytest.raises(AdapterError, match=r"columns\.speed: is not a column role"):
        read_csv(path, columns={"speed": 1})
    path.write_text("t,x,y,yaw\n")
    with pytest.raises(AdapterError, match="holds no poses, only a header"):
        read_csv(path)


def test_parquet_round_trip_and_errors(tmp_path: Path) -> None:
    tr = _traj()
    path = tmp_path / "r.parquet"
    write_parquet(tr, path)
    _same(tr, read_parquet(path))
    _same(tr, read_trajectory(path))
    bad = tmp_path / "bad.parquet"
    bad.write_bytes(b"PAR1 not really")
    with pytest.raises(AdapterError, match=r"bad\.parquet: is not a readable Parquet file"):
        read_parquet(bad)


def test_unknown_format(tmp_path: Path) -> None:
    path = tmp_path / "x.dat"
    path.write_text("1 2 3\n")
    with pytest.raises(AdapterError, match="cannot tell the trajectory format"):
        read_trajectory(path)


_token = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(-(10**20), 10**20).map(str),
    st.sampled_from(["-", ".", "1e", "1.2.3", "+", "e5", "#", "nan", "-0", "1_0", "٣"]),
    st.text(alphabet="0123456789.eE+-x#", min_size=1, max_size=6),
)
_line = st.lists(_token, min_size=0, max_size=10).map(" ".join)
_file = st.lists(_line, min_size=0, max_size=8).map("\n".join)


@settings(
    max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(text=_file)
def test_tum_parser_raises_only_adapter_error(tmp_path: Path, text: str) -> None:
    path = tmp_path / "fuzz.tum"
    path.write_text(text, encoding="utf-8")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", AdapterWarning)
        try:
            tr = read_tum(path)
        except AdapterError as exc:
            assert "\n" not in str(exc)
            return
    assert len(tr) >= 1 and bool(np.all(np.diff(tr.t_s) > 0))


@settings(
    max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(data=st.binary(max_size=200), header=st.booleans())
def test_csv_parser_raises_only_adapter_error(tmp_path: Path, data: bytes, header: bool) -> None:
    path = tmp_path / "fuzz.csv"
    path.write_bytes((b"t,x,y,yaw\n" if header else b"") + data.replace(b" ", b","))
    try:
        tr = read_csv(path)
    except AdapterError as exc:
        assert "\n" not in str(exc)
        return
    assert np.isfinite(tr.xy_m).all()


@settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    values=st.lists(
        st.tuples(*[st.floats(-1e6, 1e6, allow_nan=False) for _ in range(4)]),
        min_size=1,
        max_size=20,
    )
)
def test_tum_parser_reads_back_what_is_written(
    tmp_path: Path, values: list[tuple[float, ...]]
) -> None:
    t = np.arange(len(values), dtype=np.float64)
    arr = np.array(values)
    path = tmp_path / "rt.tum"
    rows = zip(t, values, strict=True)
    lines = [f"{float(ti)!r} {a!r} {b!r} {c!r} 0 0 0 1" for ti, (a, b, c, _) in rows]
    path.write_text("\n".join(lines) + "\n")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", AdapterWarning)
        tr = read_tum(path)
    np.testing.assert_array_equal(tr.xy_m, arr[:, :2])


# ---------------------------------------------------------------- large files, every reader


def _awkward_tum(path: Path, n: int, seed: int) -> None:
    """A TUM file with a header, tilted, non-unit and tiny quaternions, z spanning metres."""
    rng = np.random.default_rng(seed)
    table = np.zeros((n, 8))
    table[:, 0] = 1_305_031_102.175304 + np.cumsum(rng.uniform(0.001, 0.1, n))
    table[:, 1:4] = np.cumsum(rng.normal(size=(n, 3)), axis=0)
    table[:, 4:8] = rng.normal(size=(n, 4)) * rng.choice([1e-170, 1e-3, 1.0, 1e5], size=(n, 1))
    table[::7, 4:6] = 0.0  # planar ones
    with path.open("w") as fh:
        fh.write("# timestamp tx ty tz qx qy qz qw\n# a second comment\n")
        for row in table.tolist():
            fh.write(" ".join(map(repr, row)) + "\n")


@pytest.mark.parametrize("seed", [1, 2])
def test_large_file_readers_give_the_same_trajectory_and_warnings(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, seed: int
) -> None:
    path = tmp_path / "big.tum"
    _awkward_tum(path, 3001, seed)

    def read() -> tuple[Trajectory, list[str]]:
        with warnings.catch_warnings(record=True) as record:
            warnings.simplefilter("always")
            tr = read_tum(path)
        return tr, [f"{w.category.__name__}: {w.message} @{w.filename}" for w in record]

    want, want_warnings = read()
    assert any("tilt up to" in w for w in want_warnings)
    monkeypatch.setattr(_scan, "ARROW_AFTER_BYTES", 0)
    read_through: list[int] = []
    real = _scan.regular_batches

    def batches(*args: object) -> Iterator[list[np.ndarray]]:
        yield from real(*args)  # type: ignore[arg-type]
        read_through.append(1)

    monkeypatch.setattr(tum_file, "regular_batches", batches)
    got, got_warnings = read()
    assert read_through == [1]  # read by pyarrow, batch by batch
    for field in ("t_s", "xy_m", "yaw_rad"):
        assert np.array_equal(getattr(got, field), getattr(want, field)), field
    assert got_warnings == want_warnings


def test_a_large_irregular_tum_file_is_read_once_by_pyarrow(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = tmp_path / "big.tum"
    _awkward_tum(path, 500, 3)
    with path.open("a") as fh:
        fh.write("\n")  # a blank line at the end: not for pyarrow's reader
    monkeypatch.setattr(_scan, "ARROW_AFTER_BYTES", 0)
    tried = []
    real = _scan.regular_batches
    monkeypatch.setattr(tum_file, "regular_batches", lambda *a: tried.append(1) or real(*a))
    monkeypatch.setattr(_scan, "regular_batches", lambda *a: tried.append(2) or real(*a))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", AdapterWarning)
        assert len(read_tum(path)) == 500
    assert tried == [1]  # then loadtxt, without trying pyarrow again


@pytest.mark.parametrize(
    ("line", "text", "message"),
    [
        (100, "{t} 0 0 0 0 0 0 0", r"big\.tum:100: the quaternion qx qy qz qw is all zeros"),
        (101, "0.5 0 0 0 0 0 0 1", r"big\.tum:101: time stamp 0\.5 does not come after"),
        (102, "{t} 0 0 0 0 0 1 1 1", r"big\.tum:102: a TUM line has 8 numbers .*, found 9$"),
        (2900, "{t} 0 0 0 0 0 0 0", r"big\.tum:2900: the quaternion qx qy qz qw is all zeros"),
        (2901, "0.5 0 0 0 0 0 0 1", r"big\.tum:2901: time stamp 0\.5 does not come after"),
        (2902, "{t} 0 0 0 0 0 1", r"big\.tum:2902: a TUM line has 8 numbers .*, found 7$"),
        (2903, "{t} 0 0 nan 0 0 0 1", None),  # z is not checked; the file is read
        (2904, "{t} nan 0 0 0 0 0 1", r"big\.tum:2904: the pose has a NaN or infinite value"),
        (2905, "{t} 0 0 0 0 0 0 1 # note", None),
        (2906, "", r"big\.tum:2907: time stamp"),  # a blank line, then a step back
    ],
)
def test_errors_in_a_large_file_name_their_line(
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    line: int,
    text: str,
    message: str | None,
) -> None:
    lines = ["# timestamp tx ty tz qx qy qz qw"]
    lines += [f"{i} {i * 0.1} 0 0 0 0 0 1" for i in range(1, 3001)]
    lines[line - 1] = text.format(t=line - 1)
    if not text:
        lines[line] = "0.25 0 0 0 0 0 0 1"
    path = tmp_path / "big.tum"
    path.write_text("\n".join(lines) + "\n")
    monkeypatch.setattr(_scan, "ARROW_AFTER_BYTES", 0)
    if message is None:
        assert len(read_tum(path)) == 3000
        return
    with pytest.raises(AdapterError, match=message):
        read_tum(path)


def test_large_csv_euroc_and_kitti_files_read_alike(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    tr = _traj(n=400)
    write_csv(tr, tmp_path / "p.csv")
    euroc = tmp_path / "data.csv"
    rows = [
        "#timestamp [ns],p_RS_R_x [m],p_RS_R_y [m],p_RS_R_z [m],"
        "q_RS_w [],q_RS_x [],q_RS_y [],q_RS_z []"
    ]
    for t, (x, y), yaw in zip(tr.t_s.tolist(), tr.xy_m.tolist(), tr.yaw_rad.tolist(), strict=True):
        rows.append(
            f"{int(t * 1e9)},{x!r},{y!r},0.0,{math.cos(yaw / 2)!r},0,0,{math.sin(yaw / 2)!r}"
        )
    euroc.write_text("\n".join(rows) + "\n")
    kitti = tmp_path / "00.txt"
    kitti.write_text(
        "".join(
            f"{math.cos(a)!r} {-math.sin(a)!r} 0 {x!r} "
            f"{math.sin(a)!r} {math.cos(a)!r} 0 {y!r} 0 0 1 0\n"
            for a, (x, y) in zip(tr.yaw_rad.tolist(), tr.xy_m.tolist(), strict=True)
        )
    )
    readers = [
        lambda: read_csv(tmp_path / "p.csv"),
        lambda: read_euroc(euroc),
        lambda: read_kitti(kitti, rate_hz=10.0),
    ]
    want = [r() for r in readers]
    monkeypatch.setattr(_scan, "ARROW_AFTER_BYTES", 0)
    used = []
    real = _scan._read_regular
    monkeypatch.setattr(_scan, "_read_regular", lambda *a: used.append(real(*a)) or used[-1])
    for r, w in zip(readers, want, strict=True):
        _same(r(), w)
    assert len(used) == 3 and all(v is not None for v in used)
