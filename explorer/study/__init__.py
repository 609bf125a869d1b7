"""Input files: robot files and pose files, validated into frozen objects."""

from .poses import read_poses
from .robot_file import load_robot, robot_from_mapping

__all__ = ["load_robot", "read_poses", "robot_from_mapping"]
