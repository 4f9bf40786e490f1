"""A setup file whose ground truth is a map_server map, written into a temporary folder: one
robot type ``bot`` (1 m/s, 1 rad/s, 0.2 m footprint; a 90-beam 180° laser of 5 m at 5 Hz), the
terrain's extent that of the map."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

from mrscore.adapters.map_server import write_map
from mrscore.maps.grid import OccupancyGrid

_TEMPLATE = """kind: setup
spec_version: 1
id: {setup_id}
robot_types:
  - name: bot
    locomotion: {{max_linear_speed_m_s: 1.0, max_angular_speed_rad_s: 1.0, footprint_radius_m: 0.2}}
    laser: {{beams: 90, field_of_view_deg: 180, max_range_m: 5.0, rate_hz: 5}}
fleet:
  groups: [{{robot_type: bot, count: {count}}}]
  start: {{kind: explicit, poses: [{poses}]}}
environment:
  extent: {{x_min_m: {x_min}, y_min_m: {y_min}, x_max_m: {x_max}, y_max_m: {y_max}}}
  ground_truth: {{kind: occupancy_map, yaml: gt.yaml}}
protocol: {{{protocol}}}
"""


def write_map_setup(
    folder: Path,
    setup_id: str,
    truth: OccupancyGrid,
    starts_xy_m: Sequence[tuple[float, float]],
    protocol: Mapping[str, float],
) -> Path:
    """Write ``folder/gt.yaml`` (+ image) from ``truth`` and ``folder/setup.yaml`` with one
    robot per start position (metres) and the given protocol fields; returns the setup path."""
    write_map(truth, folder / "gt.yaml")
    x_min, y_min, _ = truth.origin
    rows, cols = truth.data.shape
    text = _TEMPLATE.format(
        setup_id=setup_id,
        count=len(starts_xy_m),
        poses=", ".join(f"{{x_m: {x}, y_m: {y}}}" for x, y in starts_xy_m),
        x_min=x_min,
        y_min=y_min,
        x_max=x_min + cols * truth.resolution_m,
        y_max=y_min + rows * truth.resolution_m,
        protocol=", ".join(f"{k}: {v}" for k, v in protocol.items()),
    )
    path = folder / "setup.yaml"
    path.write_text(text)
    return path
