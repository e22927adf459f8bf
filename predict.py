"""Garment mesh from a photo, a photo pair or a video (DeepGarment Sec. 5.2):

    python predict.py ckpt=CKPT image=PHOTO [out_dir=DIR] [format=obj|ply|glb] [garment=tshirt]
    python predict.py ckpt=TWO_VIEW_CKPT image=FRONT back_image=BACK
    python predict.py ckpt=CKPT images=DIR          (or 'images=photos/*.jpg': loaded once)
    python predict.py ckpt=CKPT video=CLIP.mp4 [smooth=1.5]        (or frames=DIR)
    python predict.py ... segment=scribbles segment.scribbles=STROKES.png   (or segment=mask segment.mask=PNG)
    python predict.py ckpt=GFB_CKPT image=PHOTO body.gender=1 body.weight=0.6 [body.motion=walk body.frame=8]
    python predict.py ckpt=GFB_CKPT image=PHOTO body.mesh=BODY.obj

Writes the mesh(es) in the template's topology, the mask(s), a preview and per-stage timings
(predict.json) into out_dir or Hydra's run directory; see conf/predict.yaml.
"""

from pathlib import Path

import hydra
from omegaconf import DictConfig

from garmentnet.cli import check_overrides, one_line_errors

CONF_DIR = Path(__file__).resolve().parent / "conf"  # as config_path below


@hydra.main(version_base="1.3", config_path="conf", config_name="predict")
@one_line_errors
def main(cfg: DictConfig) -> None:
    from garmentnet.tasks.predict import predict

    predict(cfg)


if __name__ == "__main__":
    check_overrides("predict", conf_dir=CONF_DIR)
    main()
