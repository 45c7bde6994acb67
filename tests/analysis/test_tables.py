"""Tables 6.2–6.10 from a hand-made store: selection, pooling over seeds, marks, layout."""

from __future__ import annotations

import numpy as np

import hri_workbench as hw
from hri_workbench.analysis import tables
from hri_workbench.analysis.tables import FACTOR_TABLES, compare_factor, layout, select_runs

from .conftest import full_config


def _bn_store(hand_made_store, n=60):
    store = hand_made_store()
    rng = np.random.default_rng(0)
    base = rng.uniform(1, 2, size=n)
    for seed in (0, 1):
        for value, shift in (("none", 1.0), ("BN", 0.0), ("BNB", 3.0)):
            errors = base + shift + rng.normal(0, 0.05, n)
            store.add(full_config("vgg16", "biwi", batch_norm=value), seed, errors)
    # a run of another factor must not be picked up by Table 6.2
    store.add(full_config("vgg16", "biwi", dropout="11"), 0, base)
    return store


def test_select_runs_takes_the_factor_and_the_baseline_elsewhere(hand_made_store):
    store = _bn_store(hand_made_store)
    results = store.results()
    assert len(select_runs(results, "vgg16", "biwi", "batch_norm", "BN")) == 2
    assert len(select_runs(results, "vgg16", "biwi", "dropout", "11")) == 1
    # the baseline of one factor is the baseline of every factor
    assert len(select_runs(results, "vgg16", "biwi", "dropout", "10")) == 2
    assert select_runs(results, "resnet50", "biwi", "batch_norm", "BN").empty


def test_a_missing_factor_counts_as_the_baseline(hand_made_store):
    store = hand_made_store()
    store.add({"problem": "fld", "network": "resnet50"}, 0, np.ones(5))
    assert len(select_runs(store.results(), "resnet50", "fld", "pooling", "gap")) == 1
    assert select_runs(store.results(), "resnet50", "fld", "pooling", "gmp").empty


def test_seeds_are_pooled_and_the_best_variant_is_starred(hand_made_store):
    long = compare_factor(_bn_store(hand_made_store), FACTOR_TABLES["table_6_2"])
    assert list(long["variant"]) == ["none", "BN", "BNB"]
    assert set(long["n"]) == {120}  # 60 test samples x 2 seeds
    marks = dict(zip(long["variant"], long["mark"], strict=True))
    assert marks["BN"] == "***" and marks["BNB"] == "°°°" and marks["none"] == ""
    assert (long["ci_low"] <= long["median"]).all() and (long["median"] <= long["ci_high"]).all()


def test_the_layout_is_the_thesiss(hand_made_store):
    spec = FACTOR_TABLES["table_6_2"]
    frame = layout(compare_factor(_bn_store(hand_made_store), spec), spec)
    assert list(frame.index) == [("biwi", "none"), ("biwi", "BN"), ("biwi", "BNB")]
    assert list(frame.columns.get_level_values(0).unique()) == ["VGG-16", "ResNet-50"]
    cell = frame.loc[("biwi", "BN"), ("VGG-16", "MAE test")]
    assert cell.startswith("[") and cell.endswith("]***")
    assert frame.loc[("biwi", "BN"), ("ResNet-50", "MAE test")] == "-"


def test_table_6_10_is_in_the_common_space(hand_made_store):
    store = hand_made_store()
    for value in ("eps-0", "eps-5"):
        store.add(full_config("vgg16", "fld", preprocessing=value), 0, np.full(9, 1.0))
    long = compare_factor(store, FACTOR_TABLES["table_6_10"])
    assert np.allclose(long["median"], 2.0)  # the hand-made store's common errors are doubled
    frame = layout(long, FACTOR_TABLES["table_6_10"])
    assert ("fld", "eps-0") in frame.index


def test_figure_6_4_is_the_range_of_the_medians(hand_made_store):
    store = hand_made_store()
    for value, metric in (("FC1", 5.0), ("CB5", 3.0), ("CB4", 4.0)):
        for seed, jitter in ((0, 0.0), (1, 0.2)):
            store.add(
                full_config("vgg16", "biwi", finetune_from=value), seed, np.ones(4), metric + jitter
            )
    fig = tables.figure_6_4_data(store)
    row = fig[(fig["factor"] == "FT") & (fig["network"] == "VGG-16")].iloc[0]
    assert np.isclose(row["improvement"], 2.0) and row["best"] == "CB5" and row["worst"] == "FC1"


def test_an_empty_store_gives_empty_tables_in_the_thesiss_layout(hand_made_store):
    store = hand_made_store()
    store.rows.append({"key": "x", "run": "other.run", "seed": 0})  # a run of another study
    spec = FACTOR_TABLES["table_6_3"]
    long = compare_factor(store, spec)
    frame = layout(long, spec)
    assert frame.empty and list(frame.columns.get_level_values(1)) == [
        "MAE test",
        "MSE train",
        "MSE valid",
        "MSE test",
    ]


def test_the_tables_are_registered_for_study_table(hand_made_store):
    build = hw.study.registry.load_table("table_6_2")
    frame = build(_bn_store(hand_made_store))  # the active profile (ci) is the store's
    assert ("biwi", "BN") in frame.index
    assert {"table_6_10", "table_6_13", "fig_6_4"} <= set(hw.study.registry.registered_tables())


def test_the_loss_curves_keep_the_profiles_batch_size_and_optimizer(hand_made_store):
    store = hand_made_store()
    batch = hw.profile("ci").analysis.batch_size_vgg  # 32: a quarter of §6.3.2's 128
    curve = {"problem": "fld", "network": "vgg16", "early_stopping": False, "profile": "ci"}
    runs = [("adadelta", batch), ("adam", batch), ("adam", 128), ("adadelta", 8), ("adam", 8)]
    for optimizer, batch_size in runs:
        store.add({**curve, "optimizer": optimizer, "batch_size": batch_size}, 0, np.ones(4))
    store.add(full_config("vgg16", "fld"), 0, np.ones(4))  # early stopping: no curve, no batch
    fig_6_1 = tables.loss_curves(store, "optimizer", "ci")
    assert sorted(set(fig_6_1["optimizer"])) == ["adadelta", "adam"]  # at the profile's batch
    assert len(fig_6_1) == 2 * 5  # five epochs each; adam at 128 and 8 are left out
    fig_6_2 = tables.loss_curves(store, "batch_size", "ci")
    assert sorted(set(fig_6_2["batch_size"])) == [8, batch]  # AdaDelta's only
    assert all(isinstance(v, int) for v in fig_6_2["batch_size"])  # the legend's labels
    assert set(fig_6_2["network"]) == {"VGG-16"} and set(fig_6_2["problem"]) == {"fld"}
