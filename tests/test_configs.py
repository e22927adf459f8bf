"""Every option of every config group composes, resolves and instantiates (models on meta)."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch
from hydra import compose, initialize_config_dir
from hydra.utils import instantiate
from omegaconf import OmegaConf

CONF = Path(__file__).resolve().parents[1] / "conf"
GROUPS = ("data", "representation", "space", "input", "views", "model", "loss", "trainer", "logger",
          "callbacks", "paths", "debug", "experiment")  # fmt: skip
PLAIN = ["paths.root_dir=/tmp/gn_root", "paths.output_dir=/tmp/gn_out"]
EXPERIMENTS = sorted(p.stem for p in (CONF / "experiment").glob("*.yaml"))


def options(group: str) -> list[str]:
    return sorted(p.stem for p in (CONF / group).glob("*.yaml"))


def compose_train(overrides: list[str]):
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose("train", overrides=[*PLAIN, *overrides])


def test_twelve_paper_experiments_and_the_baseline():
    paper = {
        "t1_gfg_pca", "t1_gfg_full", "t1_gfg_full_silhouette", "t1_gfg_full_normals",
        "t1_gfg_full_normalsexp", "t1_gfg_full_normals_2view_max", "t1_gfb_full",
        "t1_gfb_full_normals", "t2_gfg_full", "t2_gfg_full_silhouette", "t2_gfg_full_normals",
        "t2_gfg_full_normals_2view_concat",
    }  # fmt: skip
    assert paper | {"t1_gfg_full_channelconcat", "t1_gfb_full_blend"} <= set(EXPERIMENTS)
    for name in EXPERIMENTS:
        text = (CONF / "experiment" / f"{name}.yaml").read_text()
        assert text.startswith("# @package _global_"), name


@pytest.mark.parametrize(("group", "option"), [(g, o) for g in GROUPS for o in options(g)])
def test_every_option_composes_and_resolves(group, option):
    cfg = compose_train([f"{group}={option}"])
    container = OmegaConf.to_container(cfg, resolve=True)
    assert container["data"]["representation"] in ("gfg", "gfb", "gfb_fixed", "gfb_blend")
    assert (
        "_target_" in container["data"]
        and "_target_" in container["model"]
        and "_target_" in container["trainer"]
    )


@pytest.mark.parametrize("name", EXPERIMENTS)
def test_experiment_instantiates(name):
    cfg = compose_train([f"experiment={name}"])
    assert cfg.experiment_name == name
    assert cfg.data.garment == ("dress" if name.startswith("t2") else "tshirt")
    out_dim = 20 if cfg.space.name == "pca" else 3 * 6436
    with torch.device("meta"):
        net = instantiate(cfg.model, out_dim=out_dim)
    x = torch.zeros(2, cfg.views.num, cfg.input.channels, 64, 64, device="meta")
    assert net(x).shape == (2, out_dim)
    loss = instantiate(cfg.loss)
    assert loss.required_keys
    dm = instantiate(cfg.data)
    assert dm.views == cfg.views.name and dm.representation == cfg.representation.name
    trainer_cfg = OmegaConf.to_container(cfg.trainer, resolve=True)
    assert trainer_cfg["_target_"] == "lightning.pytorch.Trainer"


def test_axis_overrides():
    cfg = compose_train(
        [
            "views=front+back",
            "model=twoview",
            "model.head=pooled",
            "data.root=/x",
            "trainer=ddp_sim",
        ]
    )
    assert cfg.views.name == "front+back" and cfg.model.views == 2 and cfg.model.head == "pooled"
    assert (
        cfg.data.root == "/x" and cfg.trainer.devices == 2 and cfg.trainer.strategy == "ddp_spawn"
    )


def test_experiment_lists_only_what_differs():
    base = OmegaConf.to_container(compose_train([]), resolve=True)
    exp = OmegaConf.to_container(compose_train(["experiment=t1_gfg_full"]), resolve=True)
    base.pop("experiment_name"), exp.pop("experiment_name")
    assert base == exp  # t1_gfg_full is the default configuration


def test_evaluate_config_composes():
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose("evaluate", overrides=["ckpt_glob=x/**/best.ckpt", *PLAIN])
    assert cfg.ckpt_glob == "x/**/best.ckpt" and cfg.split == "test"


def test_predict_and_app_configs_compose():
    """The page's config extends predict.py's: every predict setting, plus the server's own."""
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        predict = compose("predict", overrides=["image=x.jpg"])
        app = compose("app", overrides=["port=0", "segment=grabcut"])
    assert predict.ckpt is None and app.ckpt is None  # null: the shipped model
    assert app.port == 0 and app.segment.name == "grabcut" and app.pair_ckpt is None
    assert set(predict) - {"task_name"} <= set(app)


GENERATE_GROUPS = ("garment", "garment/material", "body", "motion", "sim", "render", "size")
PREDICT_ONLY = {("garment", "auto")}  # predict.py's garment=auto: the generate task refuses it


@pytest.mark.parametrize(
    ("group", "option"),
    [(g, o) for g in GENERATE_GROUPS for o in options(g) if (g, o) not in PREDICT_ONLY],
)
def test_every_generate_option_composes_into_cloth_parameters(group, option):
    from garmentnet.synth.cloth.simulate import cloth_params

    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose("generate", overrides=[f"{group}={option}"])
    OmegaConf.to_container(cfg, resolve=True)
    params = cloth_params(cfg.garment.material, cfg.sim.contact, cfg.sim.gravity)
    assert params.gravity[2] < 0 and params.density > 0
    assert cfg.garment.material.name in options("garment/material")


def test_generate_refuses_garment_auto_in_one_line(tmp_path):
    from garmentnet.errors import UserError
    from garmentnet.tasks.generate import generate

    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose("generate", overrides=["garment=auto", f"out_dir={tmp_path / 'd'}"])
    with pytest.raises(UserError, match="garment=auto: predict.py's"):
        generate(cfg)
    assert not (tmp_path / "d").exists()
