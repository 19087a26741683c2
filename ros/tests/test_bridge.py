"""`mcrsim ros` against a real roscore on the loopback interface.

The bridge runs the shipped planar calibration scene (the validation instrument in the obstacle-free phantom,
20 mm inserted, 20 mT along the insertion axis). A rospy client commands a field across the instrument, an
insertion speed and a gamepad, sends malformed commands, pauses the node, and finally replays the recorded
inputs with `mcrsim run`: the replay must be bit-identical to what the bridge simulated.
Every process started here (roscore with its master and rosout, the bridge) is stopped, also on failure.
"""
import json
import math
import os
import pathlib
import signal
import socket
import subprocess
import threading
import time

import pytest

rospy = pytest.importorskip("rospy", reason="python3-rospy is not installed: the ROS bridge test is skipped")
from geometry_msgs.msg import PoseStamped, Vector3, Vector3Stamped  # noqa: E402
from nav_msgs.msg import Path  # noqa: E402
from rosgraph_msgs.msg import Log  # noqa: E402
from sensor_msgs.msg import Joy  # noqa: E402
from std_msgs.msg import Float64, Float64MultiArray  # noqa: E402
from std_srvs.srv import Trigger  # noqa: E402
from visualization_msgs.msg import MarkerArray  # noqa: E402

MCRSIM = os.environ.get("MCRSIM", "build/apps/mcrsim/mcrsim")
SOURCE = pathlib.Path(os.environ.get("MCRSIM_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
SCENE = SOURCE / "scenes" / "planar_calibration.yaml"
FIELD = 0.02  # T, the scene's and the commands' magnitude


def free_port():
    """11311 when it is free, else any free port."""
    for port in (11311, 0):
        with socket.socket() as s:
            try:
                s.bind(("127.0.0.1", port))
            except OSError:
                continue
            return s.getsockname()[1]
    raise RuntimeError("no free port")


def stop(process, timeout=15.0):
    """SIGINT to the process group (roscore's children too), then SIGKILL."""
    if process.poll() is not None:
        return
    try:
        os.killpg(process.pid, signal.SIGINT)
        process.wait(timeout=timeout)
    except (subprocess.TimeoutExpired, ProcessLookupError):
        try:
            os.killpg(process.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        process.wait(timeout=5)


def wait_for(condition, timeout, what):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if condition():
            return
        time.sleep(0.05)
    raise AssertionError(f"timed out after {timeout} s waiting for {what}")


class Listener:
    """The latest message of every bridge topic, the receipt times of each, and the node's log lines."""

    def __init__(self):
        self.lock = threading.Lock()
        self.latest, self.count, self.first, self.keys, self.logs = {}, {}, {}, {}, []
        self.advancer = []  # (simulated t, inserted length, force, speed)
        self.anatomy_points = 0
        self.field_arrows = 0
        for topic, kind in [("tip_pose", PoseStamped), ("shape", Path), ("markers", MarkerArray),
                            ("field", Vector3Stamped), ("advancer", Float64MultiArray), ("contact_force", Float64)]:
            rospy.Subscriber("/mcrsim/" + topic, kind, self.on_message, callback_args=topic, queue_size=50)
        rospy.Subscriber("/rosout", Log, self.on_log, queue_size=100)

    def on_message(self, msg, topic):
        # A publication's identity: its stamp (its simulated time for the advancer), so that a message that
        # reaches this client twice (rospy can hold two connections to one publisher) counts once.
        if hasattr(msg, "header"):
            key = msg.header.stamp
        elif topic == "markers":
            key = msg.markers[0].header.stamp if msg.markers else None
        elif topic == "advancer":
            key = tuple(msg.data)
        else:
            key = None
        with self.lock:
            if key is not None and self.keys.get(topic) == key:
                return
            self.keys[topic] = key
            self.latest[topic] = msg
            self.count[topic] = self.count.get(topic, 0) + 1
            self.first.setdefault(topic, time.monotonic())
            if topic == "advancer":
                self.advancer.append(tuple(msg.data))
            if topic == "markers":
                for m in msg.markers:
                    if m.ns == "anatomy":
                        self.anatomy_points = max(self.anatomy_points, len(m.points))
                self.field_arrows = max(self.field_arrows, sum(m.ns == "field" for m in msg.markers))

    def on_log(self, msg):
        if msg.name == "/mcrsim":
            with self.lock:
                self.logs.append((msg.level, msg.msg))

    def get(self, topic):
        with self.lock:
            return self.latest.get(topic)

    def sim_time(self):
        msg = self.get("advancer")
        return msg.data[0] if msg else -1.0

    def wait_sim(self, seconds, timeout=30.0):
        start = self.sim_time()
        wait_for(lambda: self.sim_time() >= start + seconds, timeout, f"{seconds} s of simulated time")


def tip_direction(pose):
    """The tip's tangent: the local x axis of its orientation."""
    q = pose.orientation
    return (1 - 2 * (q.y * q.y + q.z * q.z), 2 * (q.x * q.y + q.w * q.z), 2 * (q.x * q.z - q.w * q.y))


def angle_deg(a, b):
    dot = sum(x * y for x, y in zip(a, b)) / (math.sqrt(sum(x * x for x in a)) * math.sqrt(sum(y * y for y in b)))
    return math.degrees(math.acos(max(-1.0, min(1.0, dot))))


@pytest.fixture(scope="module")
def bridge(tmp_path_factory):
    if not SCENE.exists():
        pytest.skip(f"{SCENE} not found")
    for tool in ("roscore",):
        if subprocess.run(["sh", "-c", f"command -v {tool}"], capture_output=True).returncode != 0:
            pytest.skip(f"{tool} is not installed: the ROS bridge test is skipped")
    tmp = tmp_path_factory.mktemp("ros")
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI=f"http://127.0.0.1:{port}", ROS_IP="127.0.0.1",
               ROS_HOME=str(tmp / "ros_home"), ROS_LOG_DIR=str(tmp / "log"))
    env.pop("ROS_HOSTNAME", None)
    os.environ.update({k: env[k] for k in ("ROS_MASTER_URI", "ROS_IP", "ROS_HOME", "ROS_LOG_DIR")})
    os.environ.pop("ROS_HOSTNAME", None)
    processes = []
    try:
        core_log = open(tmp / "roscore.log", "w")
        processes.append(subprocess.Popen(["roscore", "-p", str(port)], env=env, stdout=core_log,
                                          stderr=subprocess.STDOUT, start_new_session=True))
        import rosgraph

        def master_up():
            try:
                rosgraph.Master("/mcrsim_test").getPid()
                return True
            except Exception:
                return False

        wait_for(master_up, 30, f"roscore on 127.0.0.1:{port}")
        out = tmp / "out"
        bridge_log = open(tmp / "bridge.log", "w")
        node = subprocess.Popen([MCRSIM, "ros", str(SCENE), "--rate", "30", "--out", str(out)], env=env,
                                stdout=bridge_log, stderr=subprocess.STDOUT, start_new_session=True)
        processes.append(node)
        rospy.init_node("mcrsim_test", anonymous=True, disable_signals=True)
        listener = Listener()
        wait_for(lambda: listener.get("tip_pose") is not None and listener.sim_time() > 0.2, 60, "the first tip pose")
        yield {"node": node, "listener": listener, "out": out, "tmp": tmp}
    finally:
        for p in reversed(processes):
            stop(p)
        for f in (tmp / "roscore.log", tmp / "bridge.log"):
            if f.exists():
                print(f"--- {f.name}\n{f.read_text()[-3000:]}")


def publisher(topic, kind):
    pub = rospy.Publisher(topic, kind, queue_size=10, latch=True)
    wait_for(lambda: pub.get_num_connections() > 0, 10, f"the bridge to subscribe to {topic}")
    return pub


def test_state_topics_and_markers_arrive(bridge):
    listener = bridge["listener"]
    listener.wait_sim(1.0)
    for topic in ("tip_pose", "shape", "markers", "field", "advancer", "contact_force"):
        assert listener.get(topic) is not None, topic
    assert listener.get("tip_pose").header.frame_id == "world"
    assert len(listener.get("shape").poses) > 50  # every node of the validation instrument
    assert listener.anatomy_points > 0 and listener.anatomy_points % 3 == 0  # the phantom as triangles
    assert listener.field_arrows == 81  # the 9 x 9 grid through p0
    f = listener.get("field").vector
    assert (f.x, f.y, f.z) == (FIELD, 0.0, 0.0)  # the scene's initial field
    # Rates, for the record (timing is not asserted).
    elapsed = time.monotonic() - listener.first["tip_pose"]
    print("rates (Hz):", {t: round(n / elapsed, 1) for t, n in listener.count.items() if t != "contact_force"})


def test_the_tip_turns_towards_a_commanded_field(bridge):
    listener = bridge["listener"]
    before = tip_direction(listener.get("tip_pose").pose)
    command = Vector3(0.0, FIELD, 0.0)  # across the instrument, in the phantom's plane
    assert angle_deg(before, (0, 1, 0)) > 89.0
    pub = publisher("/mcrsim/field_command", Vector3)
    pub.publish(command)
    wait_for(lambda: listener.get("field").vector.y == FIELD, 10, "the commanded field to be applied")
    listener.wait_sim(3.0)
    after = tip_direction(listener.get("tip_pose").pose)
    turned = angle_deg(before, after)
    print(f"tip turned by {turned:.1f} deg; now {angle_deg(after, (0, 1, 0)):.1f} deg from the field")
    assert after[1] > 0.0  # towards +y, where the field points
    assert abs(after[2]) < 0.05  # stays in the phantom's plane
    assert 45.0 < turned < 75.0  # 59 deg measured
    assert angle_deg(after, (0, 1, 0)) < 45.0  # from 90 deg; 31 deg measured
    assert listener.get("tip_pose").pose.position.y > 0.0
    bridge["turned"] = turned


def test_the_inserted_length_grows_at_the_commanded_speed(bridge):
    listener = bridge["listener"]
    speed = 0.01
    pub = publisher("/mcrsim/insertion_speed", Float64)
    pub.publish(Float64(speed))
    wait_for(lambda: listener.get("advancer").data[3] == speed, 10, "the commanded speed to be applied")
    t0, l0 = listener.get("advancer").data[0:2]
    wall0 = time.monotonic()
    listener.wait_sim(2.0)
    t1, l1 = listener.get("advancer").data[0:2]
    wall1 = time.monotonic()
    rate = (l1 - l0) / (t1 - t0)
    print(f"inserted {1000 * (l1 - l0):.2f} mm in {t1 - t0:.2f} s simulated, {wall1 - wall0:.2f} s wall")
    assert rate == pytest.approx(speed, rel=1e-9)  # exactly v per simulated second


def test_the_gamepad_turns_the_field_and_inserts(bridge):
    listener = bridge["listener"]
    pub = publisher("/joy", Joy)
    # Left stick pushed left, R2 three quarters down (axis -0.5), L2 released: the field along +y (the default
    # left direction), three quarters of the default top speed of 1 cm/s.
    pub.publish(Joy(axes=[1.0, 0.0, 1.0, 0.0, 0.0, -0.5, 0.0, 0.0], buttons=[0] * 13))
    wait_for(lambda: listener.get("advancer").data[3] == 0.01 * 0.75, 10, "the gamepad's speed to be applied")
    f = listener.get("field").vector
    assert (f.x, f.y, f.z) == (0.0, FIELD, 0.0)
    # Stick forward, R2 released: the field along +x, the advancer stops.
    pub.publish(Joy(axes=[0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0], buttons=[0] * 13))
    wait_for(lambda: listener.get("advancer").data[3] == 0.0, 10, "the gamepad's release to be applied")
    f = listener.get("field").vector
    assert (f.x, f.y, f.z) == (FIELD, 0.0, 0.0)


def test_malformed_commands_are_ignored_with_a_warning(bridge):
    listener = bridge["listener"]
    field_pub = publisher("/mcrsim/field_command", Vector3)
    speed_pub = publisher("/mcrsim/insertion_speed", Float64)
    joy_pub = publisher("/joy", Joy)
    field_pub.publish(Vector3(0.0, -FIELD, 0.0))
    speed_pub.publish(Float64(0.002))
    wait_for(lambda: listener.get("advancer").data[3] == 0.002, 10, "a valid speed")
    with listener.lock:
        warned = len(listener.logs)
    field_pub.publish(Vector3(float("nan"), 0.0, 0.0))
    time.sleep(0.2)
    field_pub.publish(Vector3(0.0, 5.0, 0.0))  # millitesla for tesla
    time.sleep(0.2)
    speed_pub.publish(Float64(float("inf")))
    time.sleep(0.2)
    joy_pub.publish(Joy(axes=[0.5], buttons=[]))
    wait_for(lambda: len(listener.logs) >= warned + 4, 10, "four warnings on /rosout")
    listener.wait_sim(0.5)
    with listener.lock:
        new = listener.logs[warned:]
    assert all(level == Log.WARN for level, _ in new), new
    assert any("field_command" in m and "finite" in m for _, m in new), new
    assert any("field_command" in m and "below 1 T" in m for _, m in new), new
    assert any("insertion_speed" in m and "finite" in m for _, m in new), new
    assert any("joy" in m and "axes" in m for _, m in new), new
    # The last valid commands still apply, and the node is alive and stepping.
    assert bridge["node"].poll() is None
    f = listener.get("field").vector
    assert (f.x, f.y, f.z) == (0.0, -FIELD, 0.0)
    assert listener.get("advancer").data[3] == 0.002


def test_pause_stops_the_clock(bridge):
    listener = bridge["listener"]
    rospy.wait_for_service("/mcrsim/pause", timeout=10)
    pause = rospy.ServiceProxy("/mcrsim/pause", Trigger)
    assert pause().message == "paused"
    time.sleep(0.3)
    t_paused = listener.sim_time()
    time.sleep(1.0)
    assert listener.sim_time() == t_paused
    assert pause().message == "running"
    listener.wait_sim(0.5)


def test_rosbag_records_the_bridge_topics(bridge):
    if subprocess.run(["sh", "-c", "command -v rosbag"], capture_output=True).returncode != 0:
        pytest.skip("rosbag is not installed")
    import rosbag

    bag = bridge["tmp"] / "session.bag"
    topics = ["/mcrsim/tip_pose", "/mcrsim/shape", "/mcrsim/markers", "/mcrsim/field", "/mcrsim/advancer",
              "/mcrsim/contact_force", "/tf", "/tf_static"]
    subprocess.run(["rosbag", "record", "--duration=3", "-O", str(bag)] + topics, check=True, timeout=60,
                   capture_output=True, cwd=bridge["tmp"])
    with rosbag.Bag(str(bag)) as b:
        info = b.get_type_and_topic_info().topics
        counts = {t: info[t].message_count for t in info}
        tips = [m for _, m, _ in b.read_messages(topics=["/mcrsim/tip_pose"])]
        frames = {tr.child_frame_id for _, m, _ in b.read_messages(topics=["/tf", "/tf_static"]) for tr in m.transforms}
    print("recorded:", counts)
    assert set(topics) <= set(counts)
    assert counts["/mcrsim/tip_pose"] >= 20  # about 30 Hz for up to 3 s, after the subscriptions are made
    assert tips[0].header.frame_id == "world"
    assert {"emns", "instrument_base", "tip"} <= frames


def test_reset_starts_again_from_the_scene(bridge):
    listener = bridge["listener"]
    rospy.wait_for_service("/mcrsim/reset", timeout=10)
    assert listener.sim_time() > 5.0
    assert rospy.ServiceProxy("/mcrsim/reset", Trigger)().success
    wait_for(lambda: 0.0 < listener.sim_time() < 1.0, 10, "the clock to start again")
    f = listener.get("field").vector
    assert (f.x, f.y, f.z) == (FIELD, 0.0, 0.0)  # the scene's initial field again
    assert listener.get("advancer").data[1] == pytest.approx(0.02, abs=1e-12)  # 2 cm inserted, no speed
    assert angle_deg(tip_direction(listener.get("tip_pose").pose), (1, 0, 0)) < 1e-6  # straight again
    # The session that the replay below checks: a field across the other way, and some insertion.
    publisher("/mcrsim/field_command", Vector3).publish(Vector3(0.0, -FIELD, 0.0))
    publisher("/mcrsim/insertion_speed", Float64).publish(Float64(0.004))
    listener.wait_sim(2.5)
    assert tip_direction(listener.get("tip_pose").pose)[1] < -0.3  # turning towards -y


def test_the_recorded_session_replays_bit_identically(bridge):
    node, out = bridge["node"], bridge["out"]
    stop(node)
    assert node.returncode == 0
    log = (bridge["tmp"] / "bridge.log").read_text()
    assert "real-time factor" in log
    print([line for line in log.splitlines() if line.startswith("mcrsim ros:")])
    rows = (out / "inputs_applied.csv").read_text().splitlines()
    assert rows[0] == "t,bx,by,bz,insertion_speed"
    duration = rows[-1].split(",")[0]
    replay = bridge["tmp"] / "replay"
    subprocess.run([MCRSIM, "run", str(SCENE), "--inputs", str(out / "inputs_applied.csv"), "--duration", duration,
                    "--out", str(replay), "--quiet"], check=True, timeout=120)
    assert (replay / "tip.csv").read_text() == (out / "tip.csv").read_text()
    assert (replay / "shapes.csv").read_text() == (out / "shapes.csv").read_text()
    assert (replay / "advancer.csv").read_text() == (out / "advancer.csv").read_text()
    ours, theirs = (json.loads((d / "summary.json").read_text()) for d in (out, replay))
    assert ours["steps"] == theirs["steps"] > 100
    assert ours["final_tip"] == theirs["final_tip"]  # full precision
    assert ours["final_energy"] == theirs["final_energy"]
