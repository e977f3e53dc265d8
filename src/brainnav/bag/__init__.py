"""ROS 2 bags in MCAP, written and read without a ROS installation (the ``bag`` extra).

:mod:`~brainnav.bag.writer` writes rosbag2's layout (``DIR/DIR_0.mcap`` + ``metadata.yaml``),
:mod:`~brainnav.bag.recorder` records an episode into it (``brainnav run ... --bag DIR``),
:mod:`~brainnav.bag.topics` adds a ROS 2 robot's own topics, :mod:`~brainnav.bag.reader`
reads one back (``brainnav view DIR``). See docs/robots.md, "Nav2 and bags".
"""

from brainnav.bag.writer import METADATA, BagWriter

__all__ = ["METADATA", "BagWriter"]
