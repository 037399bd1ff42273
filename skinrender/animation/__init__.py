"""Animation: clips that turn times into local node transforms (:class:`.pose.LocalPose`).

Two kinds of clip, one interface (``name``, ``duration``, ``sample(skeleton, times)``,
``framing(skeleton, timeline)``): keyframed channels as glTF stores them
(:mod:`.keyframes`), and the homework's sine-driven walk between key poses (:mod:`.walk`).
:mod:`.timeline` says which times the frames of a render show.
"""

from .keyframes import Channel, KeyframeClip, sample_channel
from .pose import LocalPose, PoseSequence, Still
from .timeline import Timeline
from .walk import WALK_DURATION, WalkClip, blend_pose, pose_rotations, walk_parameters, walk_phases

__all__ = ["Channel", "KeyframeClip", "sample_channel", "LocalPose", "PoseSequence", "Still", "Timeline",
           "WALK_DURATION", "WalkClip", "blend_pose", "pose_rotations", "walk_parameters",
           "walk_phases"]
