"""Grasp profiles: strict loading, name checks against a spec, inference for simple hands, and
printing that loads back."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
import yourdfpy

from primgrasp.hands import (
    HandError,
    check_profile_names,
    infer_profile,
    load_hand_spec,
    load_mjcf,
    load_profile,
    load_urdf,
    profile_yaml,
)
from test_hands_loaders import FRANKA, JAW_MJCF, TRI_MJCF, write, write_jaw_urdf

FULL = """schema_version: 1
palm_link: fr3_hand
palm_offset: {position: [0, 0, 0.0584], wxyz: [2, 0, 0, 0]}
approach: [0, 0, 2]
thumb: [0, -1, 0]
preshapes:
  cylindrical: {fr3_finger_joint1: 0.04}
  spherical: {fr3_finger_joint2: 0.03}
close: {fr3_finger_joint1: -1.0}
standoff: 0.08
materials: {"*": rubber, fr3_leftfinger: plastic}
mount: {position: [0, 0, 0], wxyz: [1, 0, 0, 0]}
"""


def profile_error(tmp_path: Path, text: str, *parts: str) -> str:
    p = tmp_path / "hand.yaml"
    p.write_text(text)
    with pytest.raises(HandError) as e:
        load_profile(p)
    msg = str(e.value)
    assert "\n" not in msg, msg
    assert msg.startswith(f"{p}: "), msg
    for part in parts:
        assert part in msg, f"{part!r} not in {msg!r}"
    return msg


def test_load_full_profile(tmp_path: Path) -> None:
    p = tmp_path / "hand.yaml"
    p.write_text(FULL)
    prof = load_profile(p)
    assert prof["schema_version"] == 1 and prof["palm_link"] == "fr3_hand"
    assert prof["approach"] == [0.0, 0.0, 1.0]  # normalised
    assert prof["palm_offset"] == {"position": [0.0, 0.0, 0.0584], "wxyz": [1.0, 0.0, 0.0, 0.0]}
    assert prof["preshapes"] == {
        "cylindrical": {"fr3_finger_joint1": 0.04},
        "spherical": {"fr3_finger_joint2": 0.03},
    }
    assert prof["close"] == {"fr3_finger_joint1": -1.0} and prof["standoff"] == 0.08
    assert prof["materials"] == {"*": "rubber", "fr3_leftfinger": "plastic"}
    assert set(prof) == {
        "schema_version",
        "palm_link",
        "palm_offset",
        "approach",
        "thumb",
        "preshapes",
        "close",
        "standoff",
        "materials",
        "mount",
    }
    minimal = tmp_path / "min.yaml"
    minimal.write_text("schema_version: 1\n")
    assert load_profile(minimal) == {"schema_version": 1}


@pytest.mark.parametrize(
    ("text", "parts"),
    [
        ("schema_version: 1\napproach: [0, 0, 0]\n", ("approach:", "zero length")),
        ("schema_version: 1\nthumb: [0.0, 0.0, 0.0]\n", ("thumb:", "zero length")),
        ("schema_version: 1\napproach: [0, 1, 0]\n", ("approach:", "parallel")),  # thumb -y
        ("schema_version: 1\napproach: [1, 0, 0]\nthumb: [-2, 0, 0]\n", ("thumb:", "parallel")),
        ("schema_version: 1\napproach: [0, 0]\n", ("approach:", "3 finite numbers")),
        ("schema_version: 1\napproch: [0, 0, 1]\n", ("approch:", "unknown key")),
        ("palm_link: x\n", ("schema_version:", "missing")),
        ("schema_version: '1'\n", ("schema_version:", "integer 1")),
        ("schema_version: 1.0\n", ("schema_version:", "integer 1")),
        ("schema_version: true\n", ("schema_version:", "integer 1")),
        ("schema_version: 2\n", ("schema_version:", "integer 1")),
        ("schema_version: 1\npreshapes: {power: {j: 1}}\n", ("preshapes.power:", "unknown")),
        ("schema_version: 1\npreshapes: {hook: {j: x}}\n", ("preshapes.hook.j:", "number")),
        ("schema_version: 1\npreshapes: [1]\n", ("preshapes:", "mapping")),
        ("schema_version: 1\nclose: {j: 0}\n", ("close.j:", "zero speed")),
        ("schema_version: 1\nstandoff: -0.1\n", ("standoff:", "positive")),
        ("schema_version: 1\nstandoff: .nan\n", ("standoff:", "finite")),
        ("schema_version: 1\nmaterials: {'*': 3}\n", ("materials.*:", "material name")),
        ("schema_version: 1\nmount: {position: [0, 0, 0]}\n", ("mount.wxyz:", "missing")),
        (
            "schema_version: 1\nmount: {position: [0, 0, 0], wxyz: [0, 0, 0, 0]}\n",
            ("mount.wxyz:", "zero quaternion"),
        ),
        ("schema_version: 1\npalm_offset: {pos: [0, 0, 0]}\n", ("palm_offset.pos:", "unknown")),
        ("schema_version: 1\npalm_link: 3\n", ("palm_link:", "link name")),
        ("- 1\n", ("expected a mapping",)),
        ("schema_version: [1\n", ("not valid YAML at line",)),
    ],
)
def test_profile_errors(tmp_path: Path, text: str, parts: tuple[str, ...]) -> None:
    profile_error(tmp_path, text, *parts)


def test_profile_file_not_found(tmp_path: Path) -> None:
    with pytest.raises(HandError, match=r"absent\.yaml: profile file not found$"):
        load_profile(tmp_path / "absent.yaml")


def test_profile_names_resolved_against_the_spec(tmp_path: Path) -> None:
    spec = load_urdf(write_jaw_urdf(tmp_path))
    p = tmp_path / "hand.yaml"
    p.write_text("schema_version: 1\npreshapes:\n  cylindrical: {left_joint: 0.04, fr3_j3: 0}\n")
    prof = load_profile(p)  # names are not resolved on loading
    with pytest.raises(HandError) as e:
        check_profile_names(prof, spec, p)
    assert str(e.value) == (
        f"{p}: preshapes.cylindrical.fr3_j3: no joint or DOF of that name; "
        "expected one of left_joint, right_joint"
    )
    bad = [
        ({"schema_version": 1, "palm_link": "hand"}, "palm_link: no link of that name"),
        ({"schema_version": 1, "close": {"nope": 1.0}}, "close.nope: no joint or DOF"),
        ({"schema_version": 1, "materials": {"tip": "rubber"}}, "materials.tip: no link"),
    ]
    for prof_, part in bad:
        with pytest.raises(HandError, match=part):
            check_profile_names(prof_, spec, p)
    good = {
        "schema_version": 1,
        "palm_link": "palm",
        "close": {"right_joint": -1.0},
        "materials": {"*": "rubber", "left": "glass"},
    }
    check_profile_names(good, spec, p)


def test_load_hand_spec_with_profile(tmp_path: Path) -> None:
    hand = write_jaw_urdf(tmp_path)
    prof = write(tmp_path, "jaw.yaml", "schema_version: 1\nclose: {right_joint: -2}\n")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a given profile is not inferred: no warning
        spec = load_hand_spec(hand, prof)
    assert spec["profile"] == {"schema_version": 1, "close": {"right_joint": -2.0}}
    bad = write(tmp_path, "bad.yaml", "schema_version: 1\nclose: {thumb: -2}\n")
    with pytest.raises(HandError, match=r"bad\.yaml: close\.thumb: no joint or DOF"):
        load_hand_spec(hand, bad)


def _finger_gap_after_closing(spec: dict, path: Path, fingers: tuple[str, str]) -> tuple:
    """Finger link distance (yourdfpy FK) at the inferred open preshape and a step closed."""
    prof = infer_profile(spec)
    u = yourdfpy.URDF.load(str(path), build_scene_graph=True, load_meshes=False)
    root = spec["links"][0]["name"]

    def gap(q: dict[str, float]) -> float:
        u.update_cfg(q)
        a, b = (u.get_transform(f, root)[:3, 3] for f in fingers)
        return float(np.linalg.norm(a - b))

    open_q = prof["preshapes"]["cylindrical"]
    step = {d: open_q[d] + 0.005 * prof["close"].get(d, 0.0) for d in open_q}
    return prof, gap(open_q), gap(step)


def test_infer_profile_jaw_urdf(tmp_path: Path) -> None:
    path = write_jaw_urdf(tmp_path)
    spec = load_urdf(path)
    prof, g_open, g_closed = _finger_gap_after_closing(spec, path, ("left", "right"))
    assert prof["close"] == {"left_joint": -1.0}
    assert g_closed < g_open
    # open: the DOF at the upper end of its range, where both fingers stay within limits
    assert prof["preshapes"]["cylindrical"] == {"left_joint": 0.04}
    assert prof["preshapes"]["spherical"] == prof["preshapes"]["cylindrical"]
    assert prof["palm_link"] == "palm"
    # open fingertip centres (box centres): left (0, 0.01 + 0.04 + 0.005, 0.07), right turned
    # by pi about z and 0.002 further out: (0, -0.01 - 0.042 - 0.005, 0.07)
    centroid = np.array([0.0, (0.055 - 0.057) / 2, 0.07])
    np.testing.assert_allclose(prof["approach"], centroid / np.linalg.norm(centroid), atol=1e-12)
    # the spread is along y, made perpendicular to the approach; a 1:1 tie: largest part < 0
    a = centroid / np.linalg.norm(centroid)
    thumb = np.array([0.0, -1.0, 0.0]) - a * (-a[1])
    np.testing.assert_allclose(prof["thumb"], thumb / np.linalg.norm(thumb), atol=1e-12)


def test_infer_profile_franka() -> None:
    if not FRANKA.is_file():
        pytest.skip(f"third-party hand data not present at {FRANKA}")
    spec = load_urdf(FRANKA)
    prof, g_open, g_closed = _finger_gap_after_closing(
        spec, FRANKA, ("fr3_leftfinger", "fr3_rightfinger")
    )
    assert g_closed < g_open
    # the values docs/grasp-profile.md gives for this hand
    assert prof["close"] == {"fr3_finger_joint1": -1.0}
    assert prof["preshapes"]["cylindrical"] == {"fr3_finger_joint1": 0.04}
    np.testing.assert_allclose(prof["approach"], [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(prof["thumb"], [0, -1, 0], atol=1e-12)


def test_infer_profile_mjcf_jaw(tmp_path: Path) -> None:
    import mujoco

    path = write(tmp_path, "jaw.xml", JAW_MJCF)
    prof = infer_profile(load_mjcf(path))
    assert prof["close"] == {"left": -1.0}
    m = mujoco.MjModel.from_xml_path(str(path))
    d = mujoco.MjData(m)

    def gap(q: float) -> float:
        d.qpos[:] = [q, q + 0.012]  # the equality: right = left + 0.012
        mujoco.mj_kinematics(m, d)
        return float(np.linalg.norm(d.xpos[m.body("left").id] - d.xpos[m.body("right").id]))

    q0 = prof["preshapes"]["cylindrical"]["left"]
    assert q0 == pytest.approx(0.038)  # right's limit 0.05 caps the DOF at 0.05 - 0.012
    assert gap(q0 - 0.005) < gap(q0)


def test_infer_profile_three_fingers(tmp_path: Path) -> None:
    spec = load_mjcf(write(tmp_path, "tri.xml", TRI_MJCF))
    prof = infer_profile(spec)
    a, t = np.asarray(prof["approach"]), np.asarray(prof["thumb"])
    assert abs(np.linalg.norm(a) - 1) < 1e-12 and abs(np.linalg.norm(t) - 1) < 1e-12
    assert abs(a @ t) < 1e-12
    # the fingers stand along their local z and flex about local y, so +q bends a tip towards
    # its local +x, which points away from the palm centre (x = yaw direction of its base):
    # closing is -q for the flex DOFs (and the coupled f2 tip)
    assert prof["close"]["f2_flex"] == -1.0 and prof["close"]["f3_flex"] == -1.0
    assert prof["close"]["f1_flex"] == -1.0


def test_infer_profile_needs_two_fingertips(tmp_path: Path) -> None:
    one = JAW_MJCF.replace(
        """      <body name="right" pos="0 -0.01 0.03" quat="0 0 0 1">
        <joint name="right" type="slide" axis="0 1 0" range="0 0.05" ref="0.01"/>
        <geom type="box" size="0.005 0.006 0.02" pos="0 0.005 0.02"/>
      </body>
""",
        "",
    ).replace(
        '<equality><joint joint1="right" joint2="left" polycoef="0.002 1 0 0 0"/></equality>', ""
    )
    spec = load_mjcf(write(tmp_path, "one.xml", one))
    with pytest.raises(HandError, match=r"one\.xml: grasp profile: cannot infer one: 1 fingertip"):
        infer_profile(spec)


def test_profile_yaml_round_trip(tmp_path: Path) -> None:
    spec = load_urdf(write_jaw_urdf(tmp_path))
    prof = infer_profile(spec)
    text = profile_yaml(prof)
    assert text.startswith("#")
    p = write(tmp_path, "jaw.yaml", text)
    again = load_profile(p)
    check_profile_names(again, spec, p)
    assert again == prof
    full = write(tmp_path, "full.yaml", FULL)
    loaded = load_profile(full)
    assert load_profile(write(tmp_path, "full2.yaml", profile_yaml(loaded))) == loaded


def test_inferred_profile_warns_once_per_load(tmp_path: Path) -> None:
    with pytest.warns(UserWarning) as rec:
        spec = load_hand_spec(write_jaw_urdf(tmp_path))
    msgs = [str(w.message) for w in rec]
    assert len(msgs) == 1 and "\n" not in msgs[0] and "inferred" in msgs[0]
    assert spec["profile"] == infer_profile(spec | {"profile": None})
    check_profile_names(spec["profile"], spec, "inferred")
