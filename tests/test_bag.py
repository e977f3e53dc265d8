"""``brainnav run ... --bag DIR``: the episode as a ROS 2 bag in MCAP, read back with the mcap
reader (and, where rclpy is installed, decoded by ROS 2's own deserializer)."""

from __future__ import annotations

import json
from collections import Counter
from pathlib import Path

import pytest
import yaml

from brainnav.cli.main import main
from quick_runs import no_reports

pytest.importorskip("mcap")
pytest.importorskip("mcap_ros2")

from mcap.reader import make_reader

from brainnav.ros2.bag import BagWriter
from brainnav.ros2.bag.bag_reader import messages, summarise

pytestmark = pytest.mark.slow  # episodes recorded to bags

VIEWS = ("front", "right", "back", "left")


def _topics(mcap: Path) -> tuple[Counter[str], dict[str, str]]:
    counts: Counter[str] = Counter()
    types: dict[str, str] = {}
    with mcap.open("rb") as stream:
        for schema, channel, _ in make_reader(stream).iter_messages():
            counts[channel.topic] += 1
            types[channel.topic] = schema.name if schema else "?"
    return counts, types


@pytest.fixture(scope="module")
def sim_bag(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    root = tmp_path_factory.mktemp("bag")
    code = main(["run", "move forward, turn left, move forward and stop", "--out",
                 str(root / "run"), "--bag", str(root / "episode"), "--no-experience",
                 "--width", "80", "--height", "60", *no_reports(root)])
    assert code == 0
    return root / "run", root / "episode"


def test_a_simulated_run_writes_a_bag_with_its_topics_and_counts(
        sim_bag: tuple[Path, Path]) -> None:
    run, bag = sim_bag
    steps = [json.loads(line) for line in (run / "episode.jsonl").read_text().splitlines()
             if '"type":"step"' in line]
    motions = sum(len(s["motion"]) for s in steps)
    mcap = bag / "episode_0.mcap"
    counts, types = _topics(mcap)
    expected = {"/brainnav/episode": 1, "/brainnav/summary": 1,
                "/brainnav/decision": len(steps), "/brainnav/pose": len(steps),
                "/brainnav/ground_truth": len(steps), "/odom": len(steps) + motions}
    expected |= {f"/brainnav/views/{view}/compressed": len(steps) for view in VIEWS}
    assert dict(counts) == expected
    assert types["/odom"] == "nav_msgs/msg/Odometry"
    assert types["/brainnav/decision"] == "std_msgs/msg/String"
    assert types["/brainnav/views/front/compressed"] == "sensor_msgs/msg/CompressedImage"
    # the decisions are the episode's, step by step
    decided = [json.loads(m.message.data) for m in messages(bag, ["/brainnav/decision"])]
    assert [d["step"] for d in decided] == [s["step"] for s in steps]
    assert [d["commands"] for d in decided] == [s["decision"]["commands"] for s in steps]
    # the last odometry is where the episode ended (REP 103: x forward, y left)
    odom = list(messages(bag, ["/odom"]))
    last = steps[-1]["motion"][-1]["pose"]
    position = odom[-1].message.pose.pose.position
    assert (position.x, position.y) == pytest.approx((last["y"], -last["x"]), abs=1e-6)
    assert odom[-1].message.header.frame_id == "odom"


def test_the_metadata_is_rosbag2s_and_agrees_with_the_mcap(sim_bag: tuple[Path, Path]) -> None:
    _, bag = sim_bag
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["storage_identifier"] == "mcap"
    assert info["relative_file_paths"] == ["episode_0.mcap"]
    counts, types = _topics(bag / "episode_0.mcap")
    listed = {t["topic_metadata"]["name"]: t for t in info["topics_with_message_count"]}
    assert {name: t["message_count"] for name, t in listed.items()} == dict(counts)
    assert {name: t["topic_metadata"]["type"] for name, t in listed.items()} == types
    assert all(t["topic_metadata"]["serialization_format"] == "cdr" for t in listed.values())
    assert info["message_count"] == sum(counts.values())
    summary = summarise(bag)
    assert summary.counts() == dict(counts)
    assert summary.duration * 1e9 == pytest.approx(info["duration"]["nanoseconds"])
    with (bag / "episode_0.mcap").open("rb") as stream:
        header = make_reader(stream).get_header()
    assert header.profile == "ros2"


def test_ros2_itself_decodes_the_messages(sim_bag: tuple[Path, Path]) -> None:
    pytest.importorskip("rclpy")
    from nav_msgs.msg import Odometry
    from rclpy.serialization import deserialize_message
    from sensor_msgs.msg import CompressedImage

    _, bag = sim_bag
    with (bag / "episode_0.mcap").open("rb") as stream:
        found = {channel.topic: message.data for _, channel, message in
                 make_reader(stream).iter_messages(topics=["/odom", "/brainnav/views/front/"
                                                           "compressed"])}
    odometry = deserialize_message(found["/odom"], Odometry)
    assert odometry.child_frame_id == "base_link"
    image = deserialize_message(found["/brainnav/views/front/compressed"], CompressedImage)
    assert image.format == "jpeg" and bytes(image.data[:2]) == b"\xff\xd8"  # a JPEG


def test_a_bag_is_never_written_into_a_folder_that_holds_something(tmp_path: Path) -> None:
    (tmp_path / "old.txt").write_text("keep me")
    assert main(["run", "stop", "--out", str(tmp_path / "run"), "--bag", str(tmp_path),
                 "--no-experience"]) == 2
    # nothing added to the folder, and the run that never began left no run folder
    assert sorted(p.name for p in tmp_path.iterdir()) == ["old.txt"]


def test_raw_cdr_and_values_share_one_bag(tmp_path: Path) -> None:
    from mcap_ros2._dynamic import serialize_dynamic

    from brainnav.ros2.bag.bag_writer import definition

    encode = serialize_dynamic("std_msgs/msg/String", definition("std_msgs/msg/String"))
    with BagWriter(tmp_path / "b") as bag:
        bag.write("/a", "std_msgs/msg/String", {"data": "made"}, 1_000)
        bag.write("/a", "std_msgs/msg/String", encode["std_msgs/msg/String"]({"data": "raw"}),
                  2_000)
    assert [m.message.data for m in messages(tmp_path / "b")] == ["made", "raw"]


def test_view_prints_a_bags_summary_and_converts_it(sim_bag: tuple[Path, Path], tmp_path: Path,
                                                     capsys: pytest.CaptureFixture[str]) -> None:
    _, bag = sim_bag
    assert main(["view", str(bag), "--summary"]) == 0
    printed = capsys.readouterr().out
    assert "/brainnav/decision" in printed and "nav_msgs/msg/Odometry" in printed
    pytest.importorskip("rerun", reason="the view extra (rerun-sdk) is not installed")
    from brainnav.viewer.contents import read_contents

    target = tmp_path / "bag.rrd"
    assert main(["view", str(bag / "episode_0.mcap"), "--save", str(target)]) == 0
    entities = read_contents(target).entities
    assert {"odom", "odom/trail", "brainnav/decision", "brainnav/decision/log",
            "brainnav/views/front/compressed"} <= entities
