#!/usr/bin/env python3
"""Wrap OpenPSG's PSGFormer into graph2nav's TorchScript PSG contract (docs/psg_torchscript.md).

!!! NOT RUN HERE. This script was written against the public OpenPSG sources
(Jingkang50/OpenPSG, shared/reference/psg_format.md) but has never been executed in this
project: PyTorch, mmcv-full, mmdet 2.x, OpenPSG and a PSGFormer checkpoint are not available
here. Treat it as a documented starting point; expect to adjust it to your mmdet version. !!!

Contract (what graph2nav's C++ backend loads with torch::jit::load and checks):
  input   float32 [1, 3, H, W], RGB, (pixel - mean) / std with pixel in 0..255
  output  (panoptic [H, W] int64: 0 void, k>=1 segment k-1,
           segment_classes [N] int64 0-based, segment_scores [N] float in [0,1],
           relations [M, 3] int64 (subject idx, object idx, predicate 0-based),
           relation_scores [M] float in [0,1])

Usage (in an environment with OpenPSG installed):
  python tools/wrap_psgformer.py \
      --config configs/psgformer/psgformer_r50_psg.py \
      --checkpoint epoch_60.pth --height 480 --width 640 --out psgformer_480x640.pt
  graph2nav run SEQUENCE --psg-model psgformer_480x640.pt

Conversions done here (see psg_format.md section 4):
  * object logits cls [.., 100, 134]: last column is "no object"; classes are argmax over the
    first 133 -> 0-based class ids directly (OpenPSG's Result.labels are these + 1).
  * relation logits rel [.., 100, 57]: column 0 is background; predicate = argmax over
    columns 1.. (0-based after dropping column 0), score = that softmax probability.
  * masks [B, 100, h, w] logits -> upsampled to H x W; the panoptic map is the per-pixel argmax
    over the kept segments' mask logits where sigmoid > 0.85, as _get_bboxes_single does,
    encoded as segment index + 1 (OpenPSG encodes segment_idx * 1000 + class instead).
"""

import argparse

import torch
import torch.nn.functional as F


class PsgFormerContract(torch.nn.Module):
    """Runs PSGFormer's backbone + head and re-does the post-processing in plain tensor code."""

    def __init__(self, detector, num_classes=133, max_triplets=100, mask_threshold=0.85):
        super().__init__()
        self.detector = detector  # mmdet PSGTr with PSGFormerHead (configs/psgformer/*.py)
        self.num_classes = num_classes
        self.max_triplets = max_triplets
        self.mask_threshold = mask_threshold

    def forward(self, x):
        h, w = x.shape[2], x.shape[3]
        feats = self.detector.extract_feat(x)
        img_metas = [dict(img_shape=(h, w, 3), batch_input_shape=(h, w), pad_shape=(h, w, 3),
                          ori_shape=(h, w, 3), scale_factor=1.0)]
        # PSGFormerHead.forward returns (all_cls_scores, all_bbox_preds); take the last decoder.
        all_cls_scores, all_bbox_preds = self.detector.bbox_head(feats, img_metas)
        obj_logits = all_cls_scores['cls'][-1][0]          # [100, 134]
        rel_logits = all_cls_scores['rel'][-1][0]          # [100, 57]
        sub_ids = all_cls_scores['sub_ids'][-1][0]         # [100] object query per relation
        obj_ids = all_cls_scores['obj_ids'][-1][0]
        mask_logits = all_bbox_preds['mask'][0]            # [100, h', w']

        obj_prob = obj_logits.softmax(-1)[:, : self.num_classes]
        obj_scores, obj_classes = obj_prob.max(-1)         # 0-based classes
        rel_prob = rel_logits.softmax(-1)[:, 1:]           # drop background column 0
        flat = rel_prob.reshape(-1)
        k = min(self.max_triplets, flat.numel())
        top_scores, top_idx = flat.topk(k)
        n_pred = rel_prob.shape[1]
        rel_query = top_idx // n_pred
        predicates = top_idx % n_pred                      # 0-based predicates
        subj_q = sub_ids[rel_query]
        obj_q = obj_ids[rel_query]

        # Object queries taking part in a kept triplet become the segments.
        used = torch.unique(torch.cat([subj_q, obj_q]))
        masks = F.interpolate(mask_logits[used].unsqueeze(0), size=(h, w), mode='bilinear',
                              align_corners=False)[0]
        # Pixel -> best segment among those whose mask passes the threshold.
        best_logit, best = masks.max(0)
        panoptic = torch.where(best_logit.sigmoid() > self.mask_threshold, best + 1,
                               torch.zeros_like(best))
        # Map query ids to segment indices.
        seg_of_query = torch.full((obj_logits.shape[0],), -1, dtype=torch.long)
        seg_of_query[used] = torch.arange(used.numel())
        relations = torch.stack([seg_of_query[subj_q], seg_of_query[obj_q], predicates], dim=1)
        # NOTE: OpenPSG additionally merges same-class stuff segments and thing segments with
        # IoU > 0.5 (_get_bboxes_single); add that here if you need identical panoptic output.
        return (panoptic.long(), obj_classes[used].long(), obj_scores[used].float(),
                relations.long(), top_scores.float())


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument('--config', required=True)
    ap.add_argument('--checkpoint', required=True)
    ap.add_argument('--height', type=int, default=480)
    ap.add_argument('--width', type=int, default=640)
    ap.add_argument('--out', required=True)
    args = ap.parse_args()

    from mmdet.apis import init_detector  # noqa: imported late so --help works without mmdet
    import openpsg  # noqa: F401  (registers PSGTr / PSGFormerHead with mmdet)

    detector = init_detector(args.config, args.checkpoint, device='cpu').eval()
    wrapper = PsgFormerContract(detector).eval()
    example = torch.zeros(1, 3, args.height, args.width)
    with torch.no_grad():
        # Tracing fixes H x W; mmdet's head may use Python control flow that tracing specialises.
        traced = torch.jit.trace(wrapper, example, check_trace=False, strict=False)
        out = traced(example)
    assert len(out) == 5 and out[0].shape == (args.height, args.width), 'contract violated'
    traced.save(args.out)
    print(f'wrote {args.out}: input [1,3,{args.height},{args.width}], outputs per '
          'docs/psg_torchscript.md (NOT validated in graph2nav\'s own build)')


if __name__ == '__main__':
    main()
