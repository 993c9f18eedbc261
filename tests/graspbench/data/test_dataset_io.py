"""Writing through lerobot and reading back through lerobot, datasets and graspbench.load."""

from __future__ import annotations

import contextlib
import json

import numpy as np
import pytest

import graspbench
from graspbench.data import schema
from graspbench.data.synthetic import synthetic_episodes
from graspbench.data.writer import EpisodeMeta, GraspDatasetWriter
from graspbench.errors import DatasetError, ModalityError, SchemaError


@pytest.fixture(scope="module")
def written(synthetic_root, seed):
    """What the fixture dataset was written from: (frames, meta) per episode."""
    return list(synthetic_episodes(36, seed))


def test_lerobot_reads_a_frame_with_declared_shapes(synthetic_root):
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    ds = LeRobotDataset("local/synthetic", root=synthetic_root)
    assert ds.meta.total_episodes == 36
    frame = ds[0]
    hand = graspbench.sdh_hand()
    for pad in hand.pads:
        assert tuple(frame[schema.tactile_key(pad.name)].shape) == (pad.rows * pad.cols,)
    assert tuple(frame[schema.STATE].shape) == (7,)
    assert tuple(frame[schema.WRIST_POSE].shape) == (7,)
    assert tuple(frame[schema.OBJECT_POSE].shape) == (7,)
    assert tuple(frame[schema.ACTION].shape) == (7,)
    assert frame["episode.label"] in schema.LABELS
    assert ds.meta.features[schema.STATE]["names"] == list(hand.joint_names)


def test_datasets_load_dataset_parquet_reads_every_frame(synthetic_root, written):
    import datasets

    d = datasets.load_dataset("parquet", data_files=str(synthetic_root / "data/*/*.parquet"), split="train")
    assert d.num_rows == sum(len(frames) for frames, _ in written)
    first_frames, first_meta = written[0]
    assert d[0]["episode.label"] == first_meta.label
    np.testing.assert_allclose(
        np.asarray(d[0]["observation.tactile.finger1_distal"]),
        first_frames[0]["tactile"]["finger1_distal"].reshape(-1),
        rtol=1e-6,
    )


def test_load_recovers_every_episode_field_exactly(synthetic_root, written):
    ds = graspbench.load(synthetic_root)
    eps = ds.episodes
    assert len(eps) == len(written)
    hand = ds.hand
    for i, (frames, meta) in enumerate(written):
        assert eps["length"].iloc[i] == len(frames)
        for f in schema.episode_fields(hand):
            want = getattr(meta, f.name)
            got = eps[f.name].iloc[i]
            if f.dtype == "string":
                assert got == want, (i, f.name)
            else:
                want = np.asarray(want, dtype=f.dtype).reshape(f.shape if f.shape != (1,) else ())
                np.testing.assert_array_equal(np.asarray(got), want, err_msg=f"episode {i} field {f.name}")
    np.testing.assert_array_equal(ds.labels, [m.label == "stable" for _, m in written])


def test_final_frames_and_sequences_match_what_was_written(synthetic_root, written):
    ds = graspbench.load(synthetic_root)
    final = ds.tactile(final=True)
    seq = ds.sequence(schema.tactile_key("finger2_proximal"))
    for i, (frames, _) in enumerate(written):
        for pad, arr in final.items():
            np.testing.assert_array_equal(arr[i], frames[-1]["tactile"][pad].astype(np.float32))
        assert seq.lengths[i] == len(frames)
        np.testing.assert_array_equal(
            seq[i], np.stack([f["tactile"]["finger2_proximal"] for f in frames]).astype(np.float32)
        )
    state = ds.final_frame(schema.STATE)
    assert state.shape == (36, 7) and state.dtype == np.float32
    assert final["finger1_proximal"].shape == (36, 14, 6)
    assert final["finger1_distal"].shape == (36, 13, 6)


def test_views_index_like_arrays_and_share_columns(synthetic_root):
    ds = graspbench.load(synthetic_root)
    sub = ds[np.array([5, 2, 9])]
    assert sub.shape == (3,) and len(sub) == 3
    np.testing.assert_array_equal(sub.episode_index, [5, 2, 9])
    np.testing.assert_array_equal(sub.final_frame(schema.STATE), ds.final_frame(schema.STATE)[[5, 2, 9]])
    seq = sub.sequence(schema.STATE)
    np.testing.assert_array_equal(seq[1], ds.sequence(schema.STATE)[2])
    mask = ds.labels == 1
    assert len(ds[mask]) == mask.sum()
    assert len(ds[(np.arange(4), Ellipsis)]) == 4  # the form sklearn's _safe_indexing uses


def test_filters_on_metadata(synthetic_root):
    ds = graspbench.load(synthetic_root)
    eps = ds.episodes
    boxes = ds.filter(object_class="box")
    assert len(boxes) == (eps.object_class == "box").sum() > 0
    assert set(boxes.episodes.object_class) == {"box"}
    stable_l3 = ds.filter(level=3, label="stable")
    assert len(stable_l3) == ((eps.level == 3) & (eps.label == "stable")).sum()
    some = sorted(eps.object_id.unique())[:2]
    assert len(ds.filter(object=some)) == eps.object_id.isin(some).sum()
    assert len(ds.filter(strategy=["side", "top"])) == eps.strategy.isin(["side", "top"]).sum()
    with pytest.raises(KeyError, match="no episode field 'colour'"):
        ds.filter(colour="red")


def test_restricted_view_refuses_other_modalities(synthetic_root):
    ds = graspbench.load(synthetic_root).restrict({"tactile"})
    ds.final_frame(schema.tactile_key("finger1_distal"))
    with pytest.raises(ModalityError, match="joints"):
        ds.final_frame(schema.STATE)
    with pytest.raises(ModalityError, match="sequence"):
        ds.sequence(schema.tactile_key("finger1_distal"))
    with pytest.raises(ModalityError):
        ds.episode_field("object_class")
    assert "label" not in ds.episodes.columns and "object_class" not in ds.episodes.columns
    assert len(ds.labels) == 36  # y is handed over by the harness, never hidden
    with pytest.raises(ModalityError, match="widen"):
        ds.restrict({"tactile", "pose"})


def test_lerobot_property_gives_the_torch_dataset(synthetic_root):
    ds = graspbench.load(synthetic_root)
    assert ds.lerobot.meta.total_episodes == len(ds)


def _frame(hand, **overrides):
    frame = {
        "tactile": {p.name: np.zeros(p.shape, np.float32) for p in hand.pads},
        "state": np.zeros(7),
        "wrist_pose": [0, 0, 0, 0, 0, 0, 1],
        "object_pose": [0, 0, 0, 0, 0, 0, 1],
        "action": np.zeros(7),
    }
    frame.update(overrides)
    return frame


def _meta(**overrides):
    meta = dict(
        object_id="box@1.00",
        object_class="box",
        object_scale=1.0,
        strategy="side",
        level=3,
        preshape=np.zeros(7),
        approach=[1.0, 0, 0],
        rig="test",
        seed=1,
        label="stable",
    )
    meta.update(overrides)
    return EpisodeMeta(**meta)


def test_writer_refuses_bad_frames_and_episodes(tmp_path):
    hand = graspbench.sdh_hand()
    writer = GraspDatasetWriter.create(tmp_path / "w", hand, repo_id="local/w")
    bad_tactile = _frame(hand)["tactile"] | {"finger1_distal": np.full((13, 6), -1.0)}
    with pytest.raises(SchemaError, match="finger1_distal: negative pressure"):
        writer.add_frame(**_frame(hand, tactile=bad_tactile))
    with pytest.raises(SchemaError, match=r"observation.state: shape \(6,\)"):
        writer.add_frame(**_frame(hand, state=np.zeros(6)))
    with pytest.raises(SchemaError, match="observation.wrist_pose: NaN"):
        writer.add_frame(**_frame(hand, wrist_pose=[np.nan, 0, 0, 0, 0, 0, 1]))
    with pytest.raises(SchemaError, match="no frames"):
        writer.save_episode(_meta())
    writer.add_frame(**_frame(hand))
    with pytest.raises(SchemaError, match="episode.label: unknown value 'wobbly'"):
        writer.save_episode(_meta(label="wobbly"))
    writer.save_episode(_meta())
    writer.add_frame(**_frame(hand))
    writer.save_episode(_meta(label="unstable", stage="lifted"))
    writer.finalize()
    ds = graspbench.load(tmp_path / "w")
    assert list(ds.episodes.label) == ["stable", "unstable"]
    assert graspbench.validate(tmp_path / "w") == []


def test_writer_never_writes_into_an_existing_folder(synthetic_root):
    with pytest.raises(FileExistsError, match="already exists"):
        GraspDatasetWriter.create(synthetic_root, graspbench.sdh_hand())


def test_load_errors_name_the_path(tmp_path):
    with pytest.raises(DatasetError, match="no dataset directory"):
        graspbench.load(tmp_path / "nothing")
    (tmp_path / "empty").mkdir()
    with pytest.raises(DatasetError, match="info.json: missing"):
        graspbench.load(tmp_path / "empty")


def test_skipping_lerobots_image_embedding_writes_the_same_parquet(tmp_path, seed):
    """The writer skips ``embed_images`` (nothing to embed without image features): same files as lerobot's own path."""
    import pyarrow.parquet as pq

    from graspbench.data import writer as writer_module
    from graspbench.data.lerobot_api import save_episode_module

    lerobot_module = save_episode_module()  # where this lerobot's save_episode finds embed_images

    hand = graspbench.sdh_hand()
    episodes = list(synthetic_episodes(4, seed, hand))
    calls = []
    real_embed = lerobot_module.embed_images

    def counting_embed(ds):
        calls.append(len(ds))
        return real_embed(ds)

    def write(root, skip):
        with GraspDatasetWriter.create(root, hand, repo_id="local/embed") as writer:
            for frames, meta in episodes:
                for frame in frames:
                    writer.add_frame(**frame)
                if skip:
                    writer.save_episode(meta)
                else:  # lerobot's unmodified path, embedding included
                    real_skip = writer_module._no_image_embedding
                    writer_module._no_image_embedding = lambda dataset: contextlib.nullcontext()
                    try:
                        writer.save_episode(meta)
                    finally:
                        writer_module._no_image_embedding = real_skip

    lerobot_module.embed_images = counting_embed
    try:
        write(tmp_path / "lerobot", skip=False)
        assert len(calls) == 4
        write(tmp_path / "skipped", skip=True)
        assert len(calls) == 4  # not called again
    finally:
        lerobot_module.embed_images = real_embed
    assert lerobot_module.embed_images is real_embed
    files = sorted(p.relative_to(tmp_path / "lerobot") for p in (tmp_path / "lerobot/data").rglob("*.parquet"))
    assert files
    for rel in files:
        want, got = pq.read_table(tmp_path / "lerobot" / rel), pq.read_table(tmp_path / "skipped" / rel)
        assert got.schema.equals(want.schema)
        for name in want.column_names:  # cell for cell; NaN (an unknown quality) equals NaN
            a, b = want[name].to_pylist(), got[name].to_pylist()
            if a != b:
                np.testing.assert_array_equal(np.asarray(b, dtype=float), np.asarray(a, dtype=float), err_msg=name)
        # the features stored for datasets are the same; only the in-memory fingerprint that
        # datasets' map() leaves in the schema metadata is missing
        hf_want, hf_got = (json.loads(t.schema.metadata[b"huggingface"]) for t in (want, got))
        assert hf_got == {k: v for k, v in hf_want.items() if k != "fingerprint"}
    assert (tmp_path / "skipped/meta/stats.json").read_text() == (tmp_path / "lerobot/meta/stats.json").read_text()


def test_a_synthetic_dataset_written_in_one_batch_is_the_per_episode_write(tmp_path, monkeypatch):
    """The synthetic rig saves through the batched writer; its unobserved poses are NaN columns, whose
    statistics are lerobot's own: the same fingerprint as saving episode by episode."""
    from graspbench.data.fingerprint import fingerprint
    from graspbench.data.synthetic import write_synthetic_dataset

    write_synthetic_dataset(tmp_path / "batched", 6, seed=2)
    monkeypatch.setattr(GraspDatasetWriter, "batched", lambda self: contextlib.nullcontext())
    write_synthetic_dataset(tmp_path / "per-episode", 6, seed=2)
    stats = [json.loads((tmp_path / name / "meta" / "stats.json").read_text()) for name in ("batched", "per-episode")]
    assert fingerprint(tmp_path / "batched") == fingerprint(tmp_path / "per-episode") and stats[0] == stats[1]
