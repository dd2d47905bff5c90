"""The robomimic export, opened with h5py and read as robomimic's documentation describes
its datasets (data/demo_i with obs, next_obs, actions, states, rewards, dones; total and
env_args; mask/ filter keys), with MimicGen's datagen_info."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow.parquet as pq
import pytest

from vrdemo.dataset import Dataset
from vrdemo.export import ExportError, export_robomimic
from vrdemo.export.events import episode_events

h5py = pytest.importorskip("h5py", reason="the hdf5 extra is not installed")


@pytest.fixture(scope="module")
def hdf5(dataset: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("robomimic") / "demos.hdf5"
    scenario = min(e.scenario for e in Dataset.open(dataset).episodes.values())
    export_robomimic(dataset, out, scenario=scenario)
    return out


def demos(f: Any) -> list[str]:
    return sorted(f["data"], key=lambda name: int(name.split("_")[1]))


def test_the_file_reads_as_robomimic_describes_it(hdf5: Path) -> None:
    with h5py.File(hdf5, "r") as f:
        names = demos(f)
        assert names == [f"demo_{i}" for i in range(len(names))]
        assert f["data"].attrs["total"] == sum(f[f"data/{n}"].attrs["num_samples"] for n in names)
        env = json.loads(f["data"].attrs["env_args"])
        assert {"env_name", "type", "env_kwargs"} <= set(env)
        layout = json.loads(f["data"].attrs["vrdemo"])
        for name in names:
            demo = f[f"data/{name}"]
            n = demo.attrs["num_samples"]
            assert demo["actions"].shape == (n, 8)
            assert demo["states"].shape == (n, len(layout["states"]))
            assert demo["rewards"].shape == demo["dones"].shape == (n,)
            assert demo["dones"][-1] == 1 and demo["dones"][:-1].sum() == 0
            assert demo["rewards"][-1] == float(demo.attrs["success"])
            assert set(demo["obs"]) == set(demo["next_obs"])
            for key in demo["obs"]:
                obs, following = demo["obs"][key][()], demo["next_obs"][key][()]
                assert len(obs) == n
                assert np.array_equal(following[:-1], obs[1:]) and np.array_equal(
                    following[-1], obs[-1]
                )
            assert demo["obs/robot0_eef_pos"].shape == (n, 3)
            assert demo["obs/robot0_eef_quat"].shape == (n, 4)
            assert demo["obs/events_active"].shape == (n, len(layout["events_active"]))
        masks = {key: sorted(v.decode() for v in f[f"mask/{key}"][()]) for key in f["mask"]}
        assert sorted(masks["success"] + masks["failed"]) == sorted(names)
        for name in masks["success"]:
            assert f[f"data/{name}"].attrs["success"]


def test_demos_name_their_source_and_match_its_frames(dataset: Path, hdf5: Path) -> None:
    episodes = Dataset.open(dataset).episodes
    with h5py.File(hdf5, "r") as f:
        for name in demos(f):
            demo = f[f"data/{name}"]
            episode = episodes[demo.attrs["source_iri"]]
            assert demo.attrs["seed"] == episode.meta.seed
            assert demo.attrs["instruction"] == episode.meta.instruction
            every = episode.meta.physics.log_every_steps
            steps = pq.read_table(episode.frames, columns=["step"]).column("step").to_numpy()
            on_grid = np.unique(steps[steps % every == 0])
            assert demo.attrs["num_samples"] == len(on_grid)  # the frames of the LeRobot export
            actions = pq.read_table(episode.actions).to_pylist()
            logged = {r["step"]: r for r in actions}
            first = logged[int(on_grid[0])]
            assert demo["actions"][0][7] == first["grip"]
            assert demo["actions"][0][:3].tolist() == pytest.approx([first[c] for c in "xyz"])
            q = demo["obs/robot0_eef_quat"][()].astype(np.float64)
            assert (np.einsum("ij,ij->i", q[1:], q[:-1]) >= 0).all()  # continuous


def test_datagen_info_is_mimicgens(dataset: Path, hdf5: Path) -> None:
    """Poses as 4x4 matrices; one subtask signal per action label, 1 while the action runs,
    so that its first 1 is where the action's event starts."""
    episodes = Dataset.open(dataset).episodes
    with h5py.File(hdf5, "r") as f:
        signals = json.loads(f["data"].attrs["vrdemo"])["subtask_term_signals"]
        assert signals and all(s.startswith(("Grasping", "ParticleTranslation")) for s in signals)
        for name in demos(f):
            demo = f[f"data/{name}"]
            info = demo["datagen_info"]
            eef = info["eef_pose"][()]
            rotation = eef[:, :3, :3]
            assert np.allclose(rotation @ rotation.transpose(0, 2, 1), np.eye(3), atol=1e-5)
            assert np.allclose(eef[:, :3, 3], demo["obs/robot0_eef_pos"][()], atol=1e-6)
            assert np.allclose(eef[:, 3], [0, 0, 0, 1])
            assert info["target_pose"].shape == eef.shape
            assert np.array_equal(info["gripper_action"][()][:, 0], demo["actions"][()][:, 7])
            assert set(info["object_poses"]) and all(
                info[f"object_poses/{o}"].shape == eef.shape for o in info["object_poses"]
            )
            assert list(info["subtask_term_signals"]) == signals
            times = (
                np.arange(demo.attrs["num_samples"]) / json.loads(f["data"].attrs["vrdemo"])["fps"]
            )
            for event in episode_events(episodes[demo.attrs["source_iri"]]):
                label = f"{event['type_name']}({', '.join(event['objects'])})"
                if label not in signals:
                    continue
                signal = info[f"subtask_term_signals/{label}"][()]
                first = int(np.argmax(times >= event["start"] - 1e-4))
                if first < len(signal):
                    assert signal[first] == 1


def test_same_dataset_same_file(dataset: Path, hdf5: Path, tmp_path: Path) -> None:
    again = tmp_path / "again.hdf5"
    scenario = min(e.scenario for e in Dataset.open(dataset).episodes.values())
    export_robomimic(dataset, again, scenario=scenario)
    assert again.read_bytes() == hdf5.read_bytes()


def test_cameras_become_image_observations(short_dataset: Path, tmp_path: Path) -> None:
    pytest.importorskip("imageio_ffmpeg")
    out = tmp_path / "filmed.hdf5"
    export_robomimic(short_dataset, out, cameras=["scene:64x64", "hand:64x64"])
    with h5py.File(out, "r") as f:
        demo = f["data/demo_0"]
        n = demo.attrs["num_samples"]
        for key in ("scene_image", "hand_image"):
            images = demo[f"obs/{key}"][()]
            assert images.shape == (n, 64, 64, 3) and images.dtype == np.uint8
            assert images.std() > 5
            assert np.array_equal(demo[f"next_obs/{key}"][()][:-1], images[1:])


def test_a_bad_out_is_refused(dataset: Path, tmp_path: Path) -> None:
    with pytest.raises(ExportError, match=r"\.hdf5"):
        export_robomimic(dataset, tmp_path / "demos.zip")
