"""training.common: the leaf module of the names the training modules share, and the import
graph it keeps one way (every import counted, inside functions too)."""

import ast
import importlib.util
from pathlib import Path

import pytest
import yaml

import training
from training import common, rllib_backend, train
from training.evaluate import load_policy

TRAINING = Path(training.__file__).parent


def _imports(path: Path) -> set[str]:
    """The ``training`` modules a file imports, anywhere in it."""
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module == "training":
            names |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("training."):
            names.add(node.module.split(".")[1])
        elif isinstance(node, ast.Import):
            names |= {a.name.split(".")[1] for a in node.names if a.name.startswith("training.")}
    return names - {path.stem}


def test_the_training_modules_import_each_other_one_way():
    graph = {path.stem: _imports(path) for path in TRAINING.glob("*.py")}
    assert graph["common"] == set()
    assert "rllib_backend" not in graph["rllib_module"] and "train" not in graph["rllib_backend"]
    done, visiting = set(), []

    def visit(name):
        assert name not in visiting, " → ".join([*visiting[visiting.index(name) :], name])
        if name in done:
            return
        visiting.append(name)
        for other in sorted(graph.get(name, ())):
            visit(other)
        visiting.pop()
        done.add(name)

    for name in sorted(graph):
        visit(name)


def test_the_shared_names_are_the_leaf_modules_where_they_are_documented():
    assert train.TrainConfigError is common.TrainConfigError
    assert rllib_backend.CRITICS is common.CRITICS == ("local", "central")


@pytest.mark.skipif(importlib.util.find_spec("ray") is not None, reason="ray is installed")
def test_an_rllib_checkpoint_without_ray_names_the_extra(tmp_path):
    run = tmp_path / "run"
    checkpoint = run / "checkpoints" / "rllib_40_steps"
    checkpoint.mkdir(parents=True)
    (checkpoint / rllib_backend.MANIFEST).write_text("{}")
    (run / "config.yaml").write_text(yaml.safe_dump({"env_kwargs": {"n_robots": 2}}))
    with pytest.raises(FileNotFoundError, match=r"needs ray: pip install 'coop-envs\[rllib\]'"):
        load_policy(checkpoint)
