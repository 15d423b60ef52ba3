"""pytest suite of the Python module (run by ctest as python.pytest)."""
import json
import math
import os
import subprocess

import numpy as np
import pytest

import eyeinhand


def rotation(rv):
    """Rotation matrix of a rotation vector (Rodrigues)."""
    rv = np.asarray(rv, float)
    a = np.linalg.norm(rv)
    if a == 0:
        return np.eye(3)
    k = rv / a
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(a) * kx + (1 - math.cos(a)) * kx @ kx


def report_scene(noise_px=0.3, seed=1):
    """The report's target (6 x 8 disks, pitch 32 mm, 5 stages 50 mm apart: 240 points) seen by an
    rr0994 camera; returns (truth, cam_from_object 4x4, object, image)."""
    truth = eyeinhand.Camera("rr0994", 256, 256, [400.0, 500.0, 121.0, 141.0, 2e-7])
    rows, cols = np.mgrid[0:6, 0:8]
    grid = np.c_[cols.ravel() * 32.0 - 112.0, rows.ravel() * 32.0 - 80.0]
    obj = np.vstack([np.c_[grid, np.full(48, z)] for z in (0, 50, 100, 150, 200)])
    pose = np.eye(4)
    pose[:3, :3] = rotation(np.radians([10, -8, 5]))
    pose[:3, 3] = [5, -3, 900]
    cam_pts = obj @ pose[:3, :3].T + pose[:3, 3]
    rng = np.random.default_rng(seed)
    img = truth.project(cam_pts) + rng.uniform(-noise_px, noise_px, (len(obj), 2)) * math.sqrt(3)
    return truth, pose, obj, img


def test_camera_numpy_round_trip_and_formats():
    cam = eyeinhand.Camera("opencv", 640, 480, [812.5, 809.25, 321.5, 243.75, -0.27, 0.09, 1e-3, -6e-4, 0.0, 0.0])
    assert cam.param_names == ["fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3", "skew"]
    np.testing.assert_array_equal(cam.params, [812.5, 809.25, 321.5, 243.75, -0.27, 0.09, 1e-3, -6e-4, 0.0, 0.0])
    for fmt in ("json", "opencv-yaml", "opencv-xml", "ros", "kalibr"):
        back = eyeinhand.Camera.from_text(cam.to_text(fmt), fmt)
        np.testing.assert_array_equal(back.params, cam.params)
    k1_only = eyeinhand.Camera("opencv", 640, 480, [812.5, 809.25, 321.5, 243.75, -0.27, 0, 0, 0, 0, 0])
    np.testing.assert_array_equal(eyeinhand.Camera.from_text(k1_only.to_text("visp"), "visp").params, k1_only.params)
    assert eyeinhand.Camera.from_dict(cam.to_dict()).to_dict() == cam.to_dict()
    px = cam.project(np.array([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]]))
    np.testing.assert_allclose(px[0], [321.5, 243.75])
    assert np.isnan(px[1]).all()  # behind the camera


def test_errors_carry_the_library_messages():
    cam = eyeinhand.Camera("opencv", 640, 480, [500, 500, 320, 240, 0.1, 0, 0, 0, 0.01, 0])
    with pytest.raises(eyeinhand.InputError, match="kalibr cannot hold this camera: k3 = 0.01"):
        cam.to_text("kalibr")
    with pytest.raises(ValueError, match="model rr0994 has 5 parameters, got 2"):
        eyeinhand.Camera("rr0994", 10, 10, [1, 2])
    with pytest.raises(eyeinhand.InputError, match="camera: top level: missing 'fy'"):
        eyeinhand.Camera.from_dict({"model": "opencv", "fx": 1, "image_size": [4, 4]})
    with pytest.raises(eyeinhand.InputError, match="cannot open"):
        eyeinhand.read_camera("/nonexistent/cam.yml")


def test_calibrate_recovers_the_camera_within_its_sd():
    truth, _, obj, img = report_scene()
    c = eyeinhand.calibrate([(obj, img)], 256, 256)
    r = c.to_dict()
    assert c.status == r["status"] == "ok"
    np.testing.assert_array_equal(c.camera.params, [r["camera"][n] for n in c.camera.param_names])
    np.testing.assert_array_equal(c.stddev, [r["stddev"][n] for n in c.camera.param_names])
    assert c.rms_px == r["rms_px"] and len(c.cam_from_object) == 1
    assert r["camera"]["model"] == "rr0994"
    for i, name in enumerate(["fx", "fy", "cx", "cy"]):
        sd = r["stddev"][name]
        assert abs(r["camera"][name] - truth.params[i]) < 4 * sd, name
    # The same dict as RESULT.json: a camera reads back from it.
    cam = eyeinhand.Camera.from_dict(r["camera"])
    assert cam.width == 256
    # residuals_px: measured pixel and measured - modelled, whose RMS distance is the view's rms_px.
    res = np.array(r["views"][0]["residuals_px"])
    np.testing.assert_array_equal(res[:, :2], img)
    np.testing.assert_allclose(res[:, 2:], img - cam.project(obj @ c.cam_from_object[0][:3, :3].T
                                                               + c.cam_from_object[0][:3, 3]), atol=1e-9)
    assert math.isclose(math.sqrt((res[:, 2:] ** 2).sum(axis=1).mean()), r["views"][0]["rms_px"], rel_tol=1e-12)


def test_to_dict_holds_the_projection_uncertainty_that_calibrate_writes(tmp_path):
    """to_dict() is RESULT.json: the projection sd grid too, equal to the CLI's on the same points, at
    the distance from the camera to the points' centroid (one view: its median view distance)."""
    _, _, obj, img = report_scene()
    r = eyeinhand.calibrate([(obj, img)], 256, 256).to_dict()
    pu = r["projection_uncertainty"]
    assert pu["grid"]["cols"] == 16 and pu["grid"]["rows"] == 16 and not pu["at_infinity"]
    pose = np.array(r["views"][0]["cam_from_object"])
    centroid = obj.mean(axis=0)
    assert math.isclose(pu["distance"], np.linalg.norm(pose[:3, :3] @ centroid + pose[:3, 3]), rel_tol=1e-12)
    sd = np.array(pu["grid"]["sd_px"], float)
    assert np.all(sd > 0) and pu["worst_sd_px"] == sd.max() and sd.min() <= pu["median_sd_px"] <= sd.max()
    obs = tmp_path / "OBS.json"
    obs.write_text(json.dumps({"image_size": [256, 256], "views": [{"name": "view0", "points": [
        {"object": o.tolist(), "image": i.tolist()} for o, i in zip(obj, img)]}]}))
    out = tmp_path / "RESULT.json"
    run = subprocess.run([os.environ["EYEINHAND_CLI"], "calibrate", "--out", str(out), str(obs)],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    cli = json.loads(out.read_text())["projection_uncertainty"]
    assert cli["grid"]["pixels"] == pu["grid"]["pixels"]
    np.testing.assert_allclose(cli["grid"]["sd_px"], sd, rtol=1e-9)
    assert math.isclose(cli["distance"], pu["distance"], rel_tol=1e-12)


def test_calibrate_bad_input():
    _, _, obj, img = report_scene()
    with pytest.raises(eyeinhand.InputError, match="240 object points but 239 image points"):
        eyeinhand.calibrate([(obj, img[:-1])], 256, 256)
    with pytest.raises(eyeinhand.InputError):
        eyeinhand.calibrate([(obj, img)], 256, 256, model="fisheye9")


def test_pose_with_the_true_camera():
    truth, pose, obj, img = report_scene(noise_px=0.0)
    p = eyeinhand.pose(truth, obj, img)
    m = np.array(p["cam_from_object"])
    np.testing.assert_allclose(m, pose, atol=1e-6)


def test_render_then_detect_finds_every_disk():
    cam = eyeinhand.Camera("rr0994", 512, 512, [800.0, 800.0, 256.0, 256.0, 0.0])
    pose = np.eye(4)
    pose[:3, 3] = [-112 + 0.5, -80 + 0.25, 900]
    image, centres = eyeinhand.render(cam, pose)
    assert image.shape == (512, 512) and image.dtype == np.uint16
    d = eyeinhand.detect(image, 6, 8)
    assert d["num_found"] == 48
    # Centroids of the rendered disks within a tenth of a pixel (noise-free, sharp image).
    assert np.nanmax(np.linalg.norm(d["image_points"] - centres, axis=1)) < 0.1


def chain_poses(rng, cam_from_object_of):
    """DATA.json poses at 8 random robot poses, with cam_from_object from each base_from_wrist."""
    poses = []
    for _ in range(8):
        base_from_wrist = np.eye(4)
        base_from_wrist[:3, :3] = rotation(rng.normal(0, 0.5, 3))
        base_from_wrist[:3, 3] = rng.normal(0, 100, 3) + [500, 0, 500]
        poses.append({"base_from_wrist": base_from_wrist.tolist(),
                      "cam_from_object": cam_from_object_of(base_from_wrist).tolist()})
    return poses


def test_handeye_and_validate_on_a_consistent_chain():
    rng = np.random.default_rng(4)
    wrist_from_cam = np.eye(4)
    wrist_from_cam[:3, :3] = rotation([0.1, -0.2, 1.5])
    wrist_from_cam[:3, 3] = [50.0, -30.0, 40.0]
    base_from_object = np.eye(4)
    base_from_object[:3, 3] = [600.0, 100.0, 0.0]
    poses = chain_poses(rng, lambda base_from_wrist: np.linalg.inv(base_from_wrist @ wrist_from_cam) @ base_from_object)
    x = eyeinhand.handeye({"poses": poses}, method="park")
    got = np.eye(4)
    got[:3, :3] = rotation(np.radians(x["rotation_vector_deg"]))
    got[:3, 3] = x["translation"]
    np.testing.assert_allclose(got, wrist_from_cam, atol=1e-6)
    v = eyeinhand.validate({"poses": poses}, wrist_from_cam)
    assert isinstance(v, dict) and v


def test_handeye_eye_to_hand_and_bad_options():
    # Camera fixed in the base frame, target on the gripper: base_from_wrist(i) * wrist_from_object
    # = base_from_cam * cam_from_object(i); X.json's rotation_vector_deg / translation are base_from_cam's.
    rng = np.random.default_rng(5)
    base_from_cam = np.eye(4)
    base_from_cam[:3, :3] = rotation([2.0, 0.3, -0.4])
    base_from_cam[:3, 3] = [900.0, 200.0, 700.0]
    wrist_from_object = np.eye(4)
    wrist_from_object[:3, 3] = [0.0, 20.0, 80.0]
    poses = chain_poses(rng, lambda base_from_wrist: np.linalg.inv(base_from_cam) @ base_from_wrist @ wrist_from_object)
    x = eyeinhand.handeye({"poses": poses}, method="park", mount="eye-to-hand")
    assert x["mount"] == "eye-to-hand"
    got = np.eye(4)
    got[:3, :3] = rotation(np.radians(x["rotation_vector_deg"]))
    got[:3, 3] = x["translation"]
    np.testing.assert_allclose(got, base_from_cam, atol=1e-6)
    with pytest.raises(ValueError, match="mount 'sideways'"):
        eyeinhand.handeye({"poses": poses}, mount="sideways")
    with pytest.raises(ValueError, match="robot_rotation_model 'diagonal'"):
        eyeinhand.handeye({"poses": poses}, robot_rotation_model="diagonal")


def test_shared_opencv_file_reads():
    path = os.path.join(os.environ.get("EYEINHAND_SHARED_DATA_DIR", ""), "opencv_samples_left_reference",
                        "left_intrinsics.yml")
    if not os.path.exists(path):
        pytest.skip("shared data not present")
    cam = eyeinhand.read_camera(path)
    assert cam.params[0] == 535.91573396163199


# --- robot model ---------------------------------------------------------------------------

def test_robot_franka_zero_pose_is_the_published_flange():
    # Franka's documented kinematics (modified DH, to the flange): at q = 0 the flange is at
    # x = a4 + a5 + a7 = 82.5 - 82.5 + 88 mm, z = d1 + d3 + d5 - d_flange = 333 + 316 + 384 - 107 mm,
    # pointing down (z of the flange = -z of the base).
    r = eyeinhand.Robot.preset("franka-panda")
    assert r.num_joints == 7 and r.joint_types == ["revolute"] * 7
    m = r.fk(np.zeros(7))
    np.testing.assert_allclose(m[:3, 3], [88.0, 0.0, 926.0], atol=1e-9)
    np.testing.assert_allclose(m[:3, 2], [0.0, 0.0, -1.0], atol=1e-12)


def test_robot_ik_recovers_the_readings_and_every_solution_maps_back():
    r = eyeinhand.Robot.preset("kuka-kr6-r900")
    rng = np.random.default_rng(3)
    for _ in range(20):
        q = rng.uniform(-1.2, 1.2, 6)
        target = r.fk(q)
        sols = r.ik(target)
        assert 1 <= len(sols) <= 8
        # Each solution reproduces the pose; one of them is q (angles modulo 2 pi).
        for s in sols:
            np.testing.assert_allclose(r.fk(s["q"]), target, atol=1e-8)
        wrapped = [np.abs(np.angle(np.exp(1j * (s["q"] - q)))).max() for s in sols]
        assert min(wrapped) < 1e-8


def test_robot_fk_batch_frames_and_jacobian_agree():
    r = eyeinhand.Robot.preset("aid-v5")
    q = np.radians([10.0, -20.0, 35.0, 15.0, -40.0, 25.0])
    qs = np.vstack([q, -q, 2 * q])
    batch = r.fk(qs)
    assert batch.shape == (3, 4, 4)
    for k in range(3):
        np.testing.assert_array_equal(batch[k], r.fk(qs[k]))
    frames = r.frames(q)
    assert frames.shape == (7, 4, 4)
    np.testing.assert_allclose(frames[-1] @ r.last_from_wrist, r.fk(q), atol=1e-9)
    # The geometric Jacobian's velocity rows against central differences of the wrist origin.
    j = r.jacobian(q)
    h = 1e-6
    for i in range(6):
        dq = np.zeros(6)
        dq[i] = h
        dp = (r.fk(q + dq)[:3, 3] - r.fk(q - dq)[:3, 3]) / (2 * h)
        np.testing.assert_allclose(j[:3, i], dp, atol=1e-5 * max(1.0, np.abs(dp).max()))


def test_robot_from_dict_round_trip_and_zeros():
    r = eyeinhand.Robot.preset("kuka-kr6-r900")
    q = np.radians([5.0, -60.0, 80.0, 10.0, 45.0, -30.0])
    back = eyeinhand.Robot.from_dict(r.to_dict())
    np.testing.assert_allclose(back.fk(q), r.fk(q), atol=1e-12)
    # A zero offset q0 shifts the readings: fk(q + q0) with zeros q0 is fk(q) without.
    q0 = np.radians([0.0, 1.2, -0.8, 1.5, -0.9, 0.0])
    shifted = eyeinhand.Robot.from_dict(r.to_dict())
    shifted.zeros = q0
    np.testing.assert_allclose(shifted.zeros, q0)
    np.testing.assert_allclose(shifted.fk(q + q0), r.fk(q), atol=1e-9)
    sols = shifted.ik(r.fk(q))
    assert min(np.abs(np.angle(np.exp(1j * (s["q"] - (q + q0))))).max() for s in sols) < 1e-8


PLANAR_URDF = """<robot name="planar">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="tool"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.4 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="flange" type="fixed"><parent link="l2"/><child link="tool"/><origin xyz="0.3 0 0"/></joint>
</robot>"""


def test_robot_from_urdf_is_the_planar_two_link_arm(tmp_path):
    path = tmp_path / "planar.urdf"
    path.write_text(PLANAR_URDF)
    for r in (eyeinhand.Robot.from_urdf(str(path), "base", "tool", length_scale=1000.0),
              eyeinhand.Robot.from_urdf_string(PLANAR_URDF, "base", "tool", length_scale=1000.0)):
        assert r.joint_names == ["j1", "j2"]
        for q1, q2 in [(0.0, 0.0), (0.3, -1.1), (2.0, 0.7)]:
            m = r.fk([q1, q2])
            x = 400.0 * math.cos(q1) + 300.0 * math.cos(q1 + q2)
            y = 400.0 * math.sin(q1) + 300.0 * math.sin(q1 + q2)
            np.testing.assert_allclose(m[:3, 3], [x, y, 100.0], atol=1e-9)
        # Not a 6R arm: forward kinematics only.
        with pytest.raises(eyeinhand.InputError, match="no closed-form inverse"):
            r.ik(np.eye(4))


def test_robot_errors_carry_the_library_messages(tmp_path):
    with pytest.raises(eyeinhand.InputError, match=r"unknown robot preset 'ur5' \(presets: aid-v5, kuka-kr6-r900"):
        eyeinhand.Robot.preset("ur5")
    r = eyeinhand.Robot.preset("kuka-kr6-r900")
    with pytest.raises(eyeinhand.InputError, match="q: robot kuka-kr6-r900 has 6 joints, got 2 values"):
        r.fk([0.0, 1.0])
    with pytest.raises(eyeinhand.InputError, match="finite"):
        r.fk([0.0, 0.0, math.nan, 0.0, 0.0, 0.0])
    far = np.eye(4)
    far[0, 3] = 1e5
    with pytest.raises(eyeinhand.UnreachableError, match="unreachable"):
        r.ik(far)
    bad = tmp_path / "robot.json"
    bad.write_text('{"joints": [{"axis": [0, 0, 1], "colour": 1}]}')
    with pytest.raises(eyeinhand.InputError, match=r"robot.json: field 'joints\[0\]': unknown key 'colour'"):
        eyeinhand.Robot.load(str(bad))
    with pytest.raises(eyeinhand.InputError, match="no link 'nowhere'"):
        eyeinhand.Robot.from_urdf_string(PLANAR_URDF, "base", "nowhere")
