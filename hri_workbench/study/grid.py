"""Grids: a baseline with one factor changed at a time, × seeds, as a list of keyed runs.

Chapter 6 of the thesis varies one factor of its baseline (Table 6.1) at a time, on every
problem and both networks, and repeats each configuration over seeds (§6.3, §6.4.1). A grid
file says that in a few lines (TOML, read with :mod:`tomllib`; or YAML, read with PyYAML's
``safe_load``)::

    [grid]
    name = "analysis-class"            # required
    run = "analysis.deep_regression"   # a registered run (hri_workbench.study.registry)
    seeds = 2                          # seeds 0, 1; or a list [0, 1, 2]
    profile = "class"                  # optional: the profile its runs use by default
    modules = ["my_lab.runs"]          # optional: modules that register the run

    [base]                             # optional: shared by every configuration
    epochs = 20

    [[cases]]                          # optional: each a product of axes, a baseline, factors
    problem = ["biwi", "fld"]          # an axis: a list of values (a scalar is one value)
    network = ["vgg16"]
    baseline = { batch_norm = "BN", dropout = "10" }
    vary = { batch_norm = ["BN", "none", "BNB"], dropout = ["00", "10", "01", "11"] }

Each case gives, for each point of its axes' product (in the order written): the baseline once
(``base`` updated by the axes, then by ``baseline``), then one configuration per value of each
factor of ``vary`` that differs from the baseline's. A configuration listed twice (by two cases)
is kept once, where it first appears. Without cases the grid is the one configuration ``base``.
Every configuration then runs with every seed.

A run's key is the sha256 of the canonical JSON (sorted keys, no spaces) of its run name, the
run's version, its configuration and its seed: the same run has the same key in every grid and
every process. Its ``config_key`` is the same hash without the version, which lets the store tell
a changed version of a run from a new configuration.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from ..profiles import PROFILE_NAMES
from .registry import lookup_run

__all__ = ["Grid", "GridError", "RunSpec", "canonical_json", "grid_names", "load_grid", "run_key"]

GRIDS_DIR = Path(__file__).with_name("grids")
_SUFFIXES = (".toml", ".yaml", ".yml")
_GRID_KEYS = {"name", "run", "seeds", "profile", "modules", "description"}
_SECTIONS = {"grid", "base", "cases"}


class GridError(ValueError):
    """A malformed grid: the message names the file, the entry and what was expected."""


@dataclass(frozen=True)
class RunSpec:
    """One run of a grid: a (configuration, seed) of a registered run, and its key.

    ``version`` and ``config_key`` (the key without the version) extend the interface of the
    issue; the store uses them to refuse results of another version of the run.
    """

    key: str
    run: str
    config: dict
    seed: int
    version: str = ""
    config_key: str = ""


def canonical_json(value: Any) -> str:
    """JSON with sorted keys and no spaces: the same text for the same value, in any process."""
    return json.dumps(value, sort_keys=True, separators=(",", ":"), ensure_ascii=True)


def run_key(run: str, version: str | None, config: Mapping, seed: int) -> str:
    """The sha256 (hex) of a run's canonical JSON; ``version=None`` gives its ``config_key``."""
    payload = {"run": run, "config": config, "seed": seed}
    if version is not None:
        payload["version"] = version
    return hashlib.sha256(canonical_json(payload).encode()).hexdigest()


@dataclass
class Grid:
    """A named list of runs of one registered run function.

    Attributes
    ----------
    name : str
    run : str
        The registered run's name.
    version : str
        Its registered version.
    configs : list of dict
        The configurations, in a stable order.
    seeds : list of int
    profile : str or None
        The profile its runs use when none is given.
    modules : list of str
        Modules imported to find the run (also on the workers).
    source : str
        Where it came from (a file, or ``"<configs>"``).
    """

    name: str
    run: str
    version: str
    configs: list[dict]
    seeds: list[int]
    profile: str | None = None
    modules: tuple[str, ...] = ()
    source: str = "<configs>"

    @classmethod
    def from_configs(
        cls,
        name: str,
        *,
        run: str,
        configs: Sequence[Mapping],
        seeds: int | Sequence[int] = 1,
        profile: str | None = None,
        modules: Sequence[str] = (),
    ) -> Grid:
        """A grid of the given configurations × seeds (an ``int`` n means seeds 0 … n − 1)."""
        return _build(
            {"name": name, "run": run, "seeds": seeds, "profile": profile, "modules": modules},
            [dict(c) for c in configs],
            "<configs>",
        )

    @property
    def runs(self) -> list[RunSpec]:
        """Every (configuration, seed), configuration-major, with its key."""
        out = []
        for config in self.configs:
            ck = {s: run_key(self.run, None, config, s) for s in self.seeds}
            for seed in self.seeds:
                key = run_key(self.run, self.version, config, seed)
                out.append(RunSpec(key, self.run, config, seed, self.version, ck[seed]))
        return out

    @property
    def content_hash(self) -> str:
        """The sha256 of its sorted keys: changes with any configuration, seed or version."""
        keys = sorted(spec.key for spec in self.runs)
        return hashlib.sha256("\n".join(keys).encode()).hexdigest()


def grid_names() -> list[str]:
    """The grids shipped with the package (``hri_workbench/study/grids/``)."""
    return sorted(p.stem for p in GRIDS_DIR.iterdir() if p.suffix in _SUFFIXES)


def load_grid(name_or_path: str | Path) -> Grid:
    """A grid shipped with the package (by name) or read from a ``.toml``/``.yaml``/``.yml`` file.

    Raises
    ------
    GridError
        Naming the file, the entry (``cases[1].vary.dropout``) and what was expected.
    FileNotFoundError
        When it is neither a file nor a shipped grid.
    """
    path = Path(name_or_path)
    if not path.is_file():
        shipped = [GRIDS_DIR / f"{name_or_path}{s}" for s in _SUFFIXES]
        found = [p for p in shipped if p.is_file()]
        if not found:
            raise FileNotFoundError(
                f"no grid file {str(name_or_path)!r} and no shipped grid of that name "
                f"(shipped: {', '.join(grid_names()) or 'none'})"
            )
        path = found[0]
    return _parse(path)


def _read(path: Path) -> Any:
    text = path.read_text(encoding="utf-8")
    if path.suffix == ".toml":
        try:
            return tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise GridError(f"{path}: not valid TOML: {exc}") from None
    if path.suffix in (".yaml", ".yml"):
        try:
            return yaml.safe_load(text)
        except yaml.YAMLError as exc:
            raise GridError(f"{path}: not valid YAML: {exc}") from None
    raise GridError(f"{path}: a grid file must end in .toml, .yaml or .yml")


def _fail(source: str, entry: str, expected: str, got: Any = None, *, show: bool = True) -> None:
    shown = f", got {got!r}" if show else ""
    raise GridError(f"{source}: {entry}: expected {expected}{shown}")


def _parse(path: Path) -> Grid:
    data = _read(path)
    src = str(path)
    if not isinstance(data, dict):
        _fail(src, "the file", "a table with sections [grid], [base], [[cases]]", data)
    for section in data:
        if section not in _SECTIONS:
            _fail(src, str(section), f"one of the sections {sorted(_SECTIONS)}", show=False)
    head = data.get("grid")
    if not isinstance(head, dict):
        _fail(src, "grid", "a [grid] section with name, run and seeds", head)
    for key in head:
        if key not in _GRID_KEYS:
            _fail(src, f"grid.{key}", f"one of the keys {sorted(_GRID_KEYS)}", show=False)
    base = data.get("base", {})
    if not isinstance(base, dict):
        _fail(src, "base", "a table of settings", base)
    cases = data.get("cases", [])
    if not isinstance(cases, list):
        _fail(src, "cases", "an array of tables ([[cases]])", cases)
    configs = []
    for i, case in enumerate(cases):
        configs.extend(_expand_case(src, f"cases[{i}]", base, case))
    return _build(head, configs or [dict(base)], src)


def _expand_case(src: str, entry: str, base: dict, case: Any) -> list[dict]:
    """A case's configurations: per point of its axes, the baseline then each changed factor."""
    if not isinstance(case, dict):
        _fail(src, entry, "a table of axes, baseline and vary", case)
    baseline = case.get("baseline", {})
    if not isinstance(baseline, dict):
        _fail(src, f"{entry}.baseline", "a table of settings", baseline)
    vary = case.get("vary", {})
    if not isinstance(vary, dict):
        _fail(src, f"{entry}.vary", "a table of factor = [values]", vary)
    for factor, values in vary.items():
        if not isinstance(values, list) or not values:
            _fail(src, f"{entry}.vary.{factor}", "a non-empty list of values", values)
    axes = {}
    for axis, values in case.items():
        if axis in ("baseline", "vary"):
            continue
        values = values if isinstance(values, list) else [values]
        if not values:
            _fail(src, f"{entry}.{axis}", "a non-empty list of values (an axis)", values)
        axes[axis] = values
    out = []
    for point in itertools.product(*axes.values()):
        first = {**base, **dict(zip(axes, point, strict=True)), **baseline}
        out.append(first)
        for factor, values in vary.items():
            out.extend({**first, factor: v} for v in values if first.get(factor, _MISSING) != v)
    return out


_MISSING = object()


def _seeds(src: str, seeds: Any) -> list[int]:
    if isinstance(seeds, int) and not isinstance(seeds, bool):
        if seeds < 1:
            _fail(src, "grid.seeds", "a number of seeds ≥ 1 or a list of integers", seeds)
        return list(range(seeds))
    ok = isinstance(seeds, list | tuple) and seeds
    ok = ok and all(isinstance(s, int) and not isinstance(s, bool) for s in seeds)
    if not ok or len(set(seeds)) != len(seeds):
        _fail(src, "grid.seeds", "a number of seeds ≥ 1 or a list of distinct integers", seeds)
    return list(seeds)


def _check_head(src: str, head: Mapping) -> None:
    for key in ("name", "run"):
        value = head.get(key)
        if not isinstance(value, str) or not value.strip():
            _fail(src, f"grid.{key}", "a non-empty string", value)
    if head.get("profile") is not None and head["profile"] not in PROFILE_NAMES:
        _fail(src, "grid.profile", f"one of {list(PROFILE_NAMES)}", head["profile"])
    modules = head.get("modules") or []
    if not isinstance(modules, list | tuple) or not all(isinstance(m, str) for m in modules):
        _fail(src, "grid.modules", "a list of module names", modules)


def _build(head: Mapping, configs: list[dict], src: str) -> Grid:
    _check_head(src, head)
    if "seeds" not in head:
        _fail(src, "grid.seeds", "a number of seeds or a list of seeds", show=False)
    seeds = _seeds(src, head["seeds"])
    modules = tuple(head.get("modules") or ())
    try:
        registered = lookup_run(head["run"], list(modules))
    except KeyError as exc:
        _fail(src, "grid.run", f"a registered run ({exc.args[0]})", show=False)
    unique: dict[str, dict] = {}
    for i, config in enumerate(configs):
        try:
            text = canonical_json(config)
        except (TypeError, ValueError) as exc:
            _fail(src, f"configuration {i}", f"JSON-able settings ({exc})", show=False)
        unique.setdefault(text, json.loads(text))
    return Grid(
        name=head["name"],
        run=head["run"],
        version=registered.version,
        configs=list(unique.values()),
        seeds=seeds,
        profile=head.get("profile"),
        modules=modules,
        source=src,
    )
