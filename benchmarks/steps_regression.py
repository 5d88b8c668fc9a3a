"""The report's Q4 redone: steps to catch predicted from the start state, next to the report's
MAE and RMSE (sbrlib.learners.steps_to_catch.REPORT_ERRORS). Data: the shipped fixed-ball table
("ballchase-fixed") from 5000 seeded starts (seeds 200_000..204_999), split 80/20; an MLP of
128 and 64 ReLU units (sbrlib.learners.steps_to_catch). Also prints two simpler predictors on the
same split for scale.
"""

import time

import numpy as np
import torch

import sbrlib
from sbrlib.learners.steps_to_catch import (
    REPORT_ERRORS,
    ROWS,
    StepsRegressor,
    collect,
    errors,
    features,
    split,
)


def main() -> None:
    torch.set_num_threads(1)
    start = time.perf_counter()
    data = collect(sbrlib.load_policy("ballchase-fixed"), progress=False)
    collected = time.perf_counter() - start
    x = features(data.starts)
    train, test = split(len(x))
    start = time.perf_counter()
    model = StepsRegressor().fit(x[train], data.steps[train], progress=False)
    fitted = time.perf_counter() - start
    print(f"data: {ROWS} starts in {collected:.1f} s, {data.caught.sum()} caught, steps "
          f"{data.steps.min()}..{data.steps.max()} (mean {data.steps.mean():.1f}); "
          f"{len(train)} train / {len(test)} test rows; MLP fitted in {fitted:.1f} s")
    distance = np.hypot(*(data.starts[:, 3:5] - data.starts[:, :2]).T)
    design = np.column_stack([distance, np.ones_like(distance)])
    coef = np.linalg.lstsq(design[train], data.steps[train], rcond=None)[0]
    rows = {"the report (its Q1 policy and data)": REPORT_ERRORS,
            "MLP 128-64 on the start state": errors(model.predict(x[test]), data.steps[test]),
            "linear in the start distance": errors(design[test] @ coef, data.steps[test]),
            "the training mean": errors(np.full(len(test), data.steps[train].mean()),
                                        data.steps[test])}
    print(f"{'':<38} {'MAE':>8} {'RMSE':>8}  steps")
    for name, (mae, rmse) in rows.items():
        print(f"{name:<38} {mae:8.2f} {rmse:8.2f}")


if __name__ == "__main__":
    main()
