"""Train and evaluate only the concurrent row of a revised curriculum (paper preset), seeds 1..R."""
import sys
from pathlib import Path
from curricdsl.evaluate import plan
from curricdsl.evaluate.executor import run_all
from curricdsl.evaluate.presets import PRESETS
from curricdsl.evaluate import replay
from curricdsl.evaluate.runs import compiled_for
import json, numpy as np
path, out, runs, workers = Path(sys.argv[1]), Path(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
c = compiled_for(str(path))
p = PRESETS["paper"]
seeds = list(range(1, 1 + runs))
rows, train, _ = plan.jobs(c, path, out, seeds, p.train_overrides(), p.held_out)
train = [j for j in train if j.row.kind == "concurrent"]
for o in run_all(train, workers, "concurrent"):
    pass
prob = replay.summative_problem(c, c.summative.assessment)
res = {}
for j in train:
    net = replay.final_network(Path(j.out), j.row, j.seed)
    res[j.seed] = replay.held_out(prob, net, j.seed, j.held_out).report
print(json.dumps(res, indent=1))
(out / "concurrent_summative.json").write_text(json.dumps(res, indent=1))
