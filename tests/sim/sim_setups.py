"""Tiny real setups for the simulator tests: a rectangular room (outer walls 0.2 m thick) with
optional inner walls and doors, written as a geometry file into ``tmp_path``."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from mrscore.spec.setup import Setup

Box = tuple[float, float, float, float]  # x0, y0, x1, y1


def _poly(b: Box) -> list[list[float]]:
    x0, y0, x1, y1 = b
    return [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]


def build_setup(
    folder: Path,
    *,
    width_m: float = 10.0,
    height_m: float = 10.0,
    walls: tuple[Box, ...] = (),
    doors: dict[str, Box] | None = None,
    starts: tuple[tuple[float, float], ...] = ((1.0, 1.0),),
    communication: dict[str, Any] | None = None,
    timeout_s: float = 120.0,
    localization: str = "perfect",
    position_std_m: float = 0.0,
    rotation_std_rad: float = 0.0,
    range_noise_std_m: float = 0.0,
    beams: int = 90,
    max_range_m: float = 8.0,
    events: list[dict[str, Any]] | None = None,
    target: float = 0.95,
    holonomic: bool = False,
    max_linear_speed_m_s: float = 1.2,
    navigation: dict[str, Any] | None = None,
    scan_matching: dict[str, Any] | None = None,
    setup_id: str = "test/room-v1",
) -> Setup:
    """A setup of a closed ``width_m`` x ``height_m`` room with the origin at its lower-left
    corner; ``starts`` are the robots' (x, y); ``navigation`` and ``scan_matching`` are the
    robot type's blocks of those names (left out when None)."""
    t = 0.2
    outer = [
        (0.0, 0.0, width_m, t),
        (0.0, height_m - t, width_m, height_m),
        (0.0, 0.0, t, height_m),
        (width_m - t, 0.0, width_m, height_m),
    ]
    obstacles = [
        {"id": f"wall{i}", "role": "wall", "polygon": _poly(b)}
        for i, b in enumerate([*outer, *walls])
    ]
    for name, b in (doors or {}).items():
        obstacles.append({"id": name, "role": "door", "polygon": _poly(b)})
    extent = {"x_min_m": 0.0, "y_min_m": 0.0, "x_max_m": width_m, "y_max_m": height_m}
    geometry = {"kind": "geometry", "spec_version": 1, "extent": extent, "obstacles": obstacles}
    (folder / "room.geometry.yaml").write_text(yaml.safe_dump(geometry))
    data = {
        "kind": "setup",
        "spec_version": 1,
        "id": setup_id,
        "robot_types": [
            {
                "name": "bot",
                "locomotion": {
                    "model": "holonomic" if holonomic else "differential_drive",
                    "max_linear_speed_m_s": max_linear_speed_m_s,
                    "max_angular_speed_rad_s": 5.24,
                    "footprint_radius_m": 0.25,
                },
                "laser": {
                    "beams": beams,
                    "field_of_view_deg": 360,
                    "max_range_m": max_range_m,
                    "rate_hz": 10,
                    "range_noise_std_m": range_noise_std_m,
                },
                "odometry_noise": {
                    "position_std_m": position_std_m,
                    "rotation_std_rad": rotation_std_rad,
                },
                "localization": localization,
            }
        ],
        "fleet": {
            "groups": [{"robot_type": "bot", "count": len(starts)}],
            "start": {"kind": "explicit", "poses": [{"x_m": x, "y_m": y} for x, y in starts]},
            "communication": communication or {"model": "unlimited"},
        },
        "environment": {
            "extent": extent,
            "ground_truth": {"kind": "geometry", "file": "room.geometry.yaml"},
            "events": events or [],
        },
        "protocol": {
            "target_explored_fraction": target,
            "timeout_s": timeout_s,
            "scoring_resolution_m": 0.2,
        },
    }
    if navigation is not None:
        data["robot_types"][0]["navigation"] = navigation
    if scan_matching is not None:
        data["robot_types"][0]["scan_matching"] = scan_matching
    return Setup.model_validate(data).with_base_dir(folder)
