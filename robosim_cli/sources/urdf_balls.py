"""Ball joints carried in a URDF, which has none: robosim's extension element.

robosim writes ball joint NAME as three continuous joints about z, y and x through
two massless links (model/balls.py), and names them after the joints:

    <robot name="arm" xmlns:robosim="urn:robosim:urdf:1">
      ...
      <robosim:ball joint="NAME" joints="NAME_ball_x NAME_ball_y NAME_ball_z"/>
    </robot>

`joints` lists them in roll, pitch, yaw order (about x, y, z; the yaw joint is the
one nearest the parent), so the child's orientation in the parent is URDF's
fixed-axis roll-pitch-yaw of their values. URDF parsers pass the element over
and see the three joints; MJCF writes one MuJoCo ball joint instead.
"""

from __future__ import annotations

from dataclasses import dataclass

from .urdf_closures import PREFIX, ClosureFormatError, _children, tag
from .urdf_xml import urdf_root

BALL_TAGS = frozenset((tag("ball"), f"{PREFIX}:ball"))  # as ElementTree names them


@dataclass(frozen=True)
class Ball:
    name: str
    joints: tuple[str, str, str]  # roll (about x), pitch (y), yaw (z)


def read_balls(urdf_text: str) -> tuple[Ball, ...]:
    """The ball joints a URDF carries (none for a plain URDF). Raises
    ClosureFormatError for an element that cannot be read."""
    if "ball" not in urdf_text:
        return ()
    out = []
    for element in _children(urdf_root(urdf_text), "ball"):
        name, joints = element.get("joint") or "", (element.get("joints") or "").split()
        if not name or len(joints) != 3:
            raise ClosureFormatError(
                f"<robosim:ball joint={name!r}> needs joints='ROLL PITCH YAW': three joint names"
            )
        out.append(Ball(name, (joints[0], joints[1], joints[2])))
    return tuple(out)
