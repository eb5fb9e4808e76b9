"""Experiment 2's results across runs: the paper-vs-ours table, GA against CMA-ES, Fig. 12
of a successful and an unsuccessful run.

Everything is read from what `evolve-ctrnn` and `postevaluate-ctrnn` wrote, nothing is
simulated here:

- a run folder (`run{seed}/`, either method): `run.json` (method, settings), `fitness.csv`
  (best, mean, worst per finished generation);
- a post-evaluation folder: `results.json`, whose "genotype" names the run folder (or the
  genotype file inside it) it evaluated, with the generation it came from; a run
  post-evaluated more than once is joined with the post-evaluation of its latest genotype.
  A post-evaluation of a network from none of the runs (a network file elsewhere, e.g. an
  archived run's re-evaluated with today's engine) is listed on its own, and so is one
  whose network the screening chose by another ranking than the verdicts'
  (`--rank success`; selection.VERDICT_RANK). A post-evaluation of a run's network without
  trials in the run's own profile (`--profiles 3d`, e.g. measured again after a change of
  the 3d model) adds rows to the transfer table and takes no part in the verdict. 3d rows name the version of the
  3d model they ran (params.MODEL_3D_VERSION).

Each run is judged in the profile it was evolved in (run.json's settings; `fast` for runs
from before `evolve-ctrnn --profile`, and for the paper reproduction's): the "own" profile
below. A run counts as successful when its post-evaluation in its own profile on at least
`MIN_SUCCESS_TRIALS` fresh trials ends fully assembled beyond x_Gamma in at least
`postevaluate.SUCCESS_RATE` of them (README, "When a run counts as successful"); one
evaluated on fewer trials is reported as provisional, and an unevaluated one as such. A
success is decided as soon as it is measured (the run has produced a network that
self-assembles), a failure only by a post-evaluation made once the run had finished its
planned generations (`generations_run` in its provenance; a post-evaluation from before,
or a run still going, is "unsuccessful so far" and not counted among the decided runs).
Of a run's post-evaluations the report joins the one made latest in the run (most
generations run), then of the latest network. A run folder stopped during its generation 0
(run.json, no finished generation in fitness.csv) is listed as started. The paper-vs-ours
table and Fig. 12's examples are of runs in `fast` (the reproduction's; the others are
listed in the runs table, counted per method and profile, and Fig. 12 shows them only when
no `fast` run has the verdict); GA and CMA-ES are compared between runs of one seed and profile.

`sbot-drake report-ctrnn RUNS_DIR... --post DIR --out DIR` writes `report.json`,
`report.md`, `fig12_runs.png` (best fitness per generation of every run) and Fig. 12 of a
successful and of an unsuccessful run (`fig12_successful.png`, `fig12_unsuccessful.png`)
when runs with those verdicts exist.
"""
from __future__ import annotations

import csv
import json
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from sbot_drake.evolution.checkpoint import atomic_write_text
from sbot_drake.evolution.history import read_fitness_csv
from sbot_drake.experiment2.figures import plot_fig12
from sbot_drake.experiment2.phases import PHASES
from sbot_drake.experiment2.postevaluate import SUCCESS_RATE
from sbot_drake.experiment2.selection import RANK_NAMES, VERDICT_RANK

REPRODUCTION_PROFILE = "fast"  # the paper reproduction's runs (paper vs ours; corridor.PROFILE)
MIN_SUCCESS_TRIALS = 100  # fresh trials a success verdict needs (the README's definition)
UNSUCCESSFUL_SO_FAR = "unsuccessful so far"  # below the rule, post-evaluated before the run's last generation
PAPER = {  # Sec. 5.2 and Fig. 12-15 of the paper
    "runs": 10,
    "generations": 1000,
    "successful_runs": 2,
    "best_fitness": None,  # plotted in Fig. 12, not given in the text
    "phases": PHASES,  # all four shown by the best group (Fig. 13)
    "disassembles": True,
}


class ReportError(ValueError):
    """A run or post-evaluation folder that cannot be read: the message names it."""


@dataclass
class RunSummary:
    """One evolution run: what its files say (fitness on its 5 evaluation trials)."""

    folder: str
    method: str
    seed: int
    generations_planned: int
    generations_done: int
    best_ever: float
    best_ever_generation: int
    last_best: float
    last_mean: float
    post: dict | None = None  # the post-evaluation of its best genotype, when there is one
    verdict: str = "not post-evaluated"
    profile: str = REPRODUCTION_PROFILE  # the physics it evolved in: its verdict is made in it


@dataclass
class Report:
    runs: list[RunSummary] = field(default_factory=list)
    # post-evaluations of networks from none of these runs (e.g. an archived run's, re-evaluated)
    others: list[dict] = field(default_factory=list)
    # run folders with a run.json but no finished generation yet (stopped during generation 0)
    started: list[str] = field(default_factory=list)
    # post-evaluations of these runs' networks without trials in their own profile (transfer only, e.g. 3d
    # measured again after a change of the 3d model): rows of the transfer table, no verdict
    transfers: list[dict] = field(default_factory=list)

    def by_method(self, method: str) -> list[RunSummary]:
        return [run for run in self.runs if run.method == method]


def _read_json(path: Path) -> dict:
    try:
        return json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as error:
        raise ReportError(f"{path}: cannot read it as JSON ({error})") from error


class NoFinishedGeneration(ReportError):
    """A run that has started (run.json) but not finished its generation 0 (no fitness.csv,
    or one without rows): listed as started, not an error."""


def read_run(folder: Path) -> tuple[RunSummary, object]:
    """A run folder's summary and its fitness history."""
    run = _read_json(folder / "run.json")
    if not (folder / "fitness.csv").exists():
        raise NoFinishedGeneration(f"{folder}: started, no generation finished yet")
    try:
        history = read_fitness_csv(folder / "fitness.csv")
    except (OSError, ValueError, KeyError) as error:
        raise ReportError(f"{folder / 'fitness.csv'}: cannot read it ({error})") from error
    if not history.generation:
        raise NoFinishedGeneration(f"{folder / 'fitness.csv'}: no finished generation")
    best = np.asarray(history.best)
    k = int(np.argmax(best))
    settings = run.get("settings", {})
    from sbot_drake.experiment2.evolve import saved_setting

    summary = RunSummary(
        folder=str(folder), method=run.get("method", "ga"), seed=int(settings.get("seed", -1)),
        generations_planned=int(settings.get("generations", 0)), generations_done=len(best),
        best_ever=float(best[k]), best_ever_generation=int(history.generation[k]),
        last_best=float(best[-1]), last_mean=float(history.mean[-1]), profile=saved_setting(settings, "profile"),
    )
    return summary, history


def _post_run_folder(results: dict, results_path: Path, depth: int = 0) -> Path:
    """The run folder a post-evaluation's "genotype" names: a run folder or a file in it,
    or another post-evaluation's network.json made with the same engine version (then the
    run that one names; an archived post-evaluation of another version names the run's
    folder as it was then, so it is not followed)."""
    genotype = Path(results.get("genotype", ""))
    if not genotype.is_absolute() and not genotype.exists():
        genotype = results_path.parent / genotype
    folder = genotype if genotype.is_dir() else genotype.parent
    earlier = folder / "results.json"
    if not (folder / "run.json").exists() and earlier.exists() and earlier != results_path and depth < 5:
        try:
            before = _read_json(earlier)
        except ReportError:
            before = {}  # an unreadable earlier post-evaluation: the network counts as from elsewhere
        if before and before.get("engine_version") == results.get("engine_version"):
            return _post_run_folder(before, earlier, depth + 1)
    return folder.resolve()


def _chosen_by(post: dict) -> str:
    """How a post-evaluation's network was chosen among a run's candidates (selection.py)."""
    return f"chosen on screening trials by {RANK_NAMES.get(post.get('rank'), post.get('rank'))}"


def _post_label(post: dict | None) -> str:
    """'no', or 'yes (G)' with whether that is still the run's best network."""
    if not post:
        return "no"
    after = f" after {post['generations_run']} generations" if post.get("generations_run") is not None else ""
    if post.get("selected"):
        return f"yes ({post['generation']}; {post['selected']}, {_chosen_by(post)}{after})"
    note = {True: "; the run's current best", False: "; an earlier best"}.get(post.get("current"), "")
    return f"yes ({post['generation']}{note}{after})"


def _same_network(network_path: Path, run_folder: Path):
    """Whether the post-evaluated network (its network.json) is the run's current best
    (its best genotype or parameters file, genotype.load_network): the GA's elites keep
    their genotype, so a later best-ever score is often the same network re-scored on new
    trials. None if either cannot be read."""
    from sbot_drake.experiment2.genotype import load_network

    try:
        current = load_network(run_folder)[0]
        evaluated = _read_json(network_path)["parameters"]
    except (OSError, ValueError, KeyError, ReportError):
        return None
    return bool(np.array_equal(np.asarray(current, dtype=float), np.asarray(evaluated, dtype=float)))


def verdict(post: dict, finished: bool = True, profile: str = REPRODUCTION_PROFILE) -> str:
    """'successful', 'unsuccessful' ('unsuccessful so far' while the run has generations
    to go), 'provisional: ...' from a post-evaluation's trials in `profile` (the run's own)."""
    own = post["profiles"].get(profile)
    if own is None:
        return f"not post-evaluated in {profile}"
    reached = own["success_rate"] >= SUCCESS_RATE
    word = "successful" if reached else ("unsuccessful" if finished else UNSUCCESSFUL_SO_FAR)
    if own["trials"] < MIN_SUCCESS_TRIALS:
        return f"provisional: {word} on {own['trials']} of {MIN_SUCCESS_TRIALS} trials"
    return word


def build_report(run_parents, post_dirs=()) -> tuple[Report, dict]:
    """Every run{seed}/ under the folders `run_parents`, each joined with the post-evaluation
    (in any folder under `post_dirs`) of its best genotype. Returns the report and the
    fitness histories by run folder."""
    report, histories = Report(), {}
    for parent in map(Path, run_parents):
        if not parent.is_dir():
            raise ReportError(f"{parent}: not a folder of runs")
        folders = sorted((p for p in parent.glob("run*") if (p / "run.json").exists()),
                         key=lambda p: (len(p.name), p.name))
        if not folders:
            raise ReportError(f"{parent}: no run folder (run{{seed}}/ with run.json) in it")
        for folder in folders:
            try:
                summary, history = read_run(folder)
            except NoFinishedGeneration:
                report.started.append(str(folder))
                continue
            report.runs.append(summary)
            histories[str(folder)] = history
    by_folder = {Path(run.folder).resolve(): run for run in report.runs}
    for post_dir in map(Path, post_dirs):
        if not post_dir.is_dir():
            raise ReportError(f"{post_dir}: not a folder of post-evaluations")
        for results_path in sorted(post_dir.glob("*/results.json")):
            results = _read_json(results_path)
            run = by_folder.get(_post_run_folder(results, results_path))
            if run is None:
                report.others.append(_post_summary(results, results_path))  # a network from elsewhere
                continue
            summary = _post_summary(results, results_path)
            if summary["evolved_in"] != run.profile:
                report.others.append(summary)  # a network evolved elsewhere, its folder since reused
                continue
            if run.profile not in summary["profiles"]:
                report.transfers.append({**summary, "method": run.method, "seed": run.seed, "profile": run.profile})
                continue
            if summary["selected"] and summary["rank"] != VERDICT_RANK:
                report.others.append(summary)  # an analysis (--rank success): verdicts rank by mean F
                continue
            if run.post is not None and _made_later(run.post, summary):
                continue  # a post-evaluation made earlier in the run, or of an older genotype
            run.post = summary
            run.post["current"] = _same_network(results_path.parent / "network.json", Path(run.folder))
            made_at = run.post["generations_run"]
            run.verdict = verdict(run.post, finished=made_at is not None and made_at >= run.generations_planned,
                                  profile=run.profile)
    return report, histories


def _made_later(first: dict, second: dict) -> bool:
    """Whether post-evaluation `first` was made later in its run than `second` (more
    generations run; at the same point, of a network of a later generation)."""
    def key(post):
        return (post["generations_run"] if post["generations_run"] is not None else -1,
                post["generation"] if post["generation"] is not None else -1)
    return key(first) > key(second)


def _post_summary(results: dict, results_path: Path) -> dict:
    """What the report keeps of one post-evaluation's results.json. `generations_run`: how
    many generations the run had when its network was taken (older results without it:
    the network's generation + 1, a lower bound)."""
    provenance = results.get("provenance", {})
    generation = provenance.get("generation")
    return {
        "folder": str(results_path.parent),
        "generation": generation,
        "generations_run": provenance.get("generations_run", None if generation is None else generation + 1),
        "genotype": results.get("genotype"),  # what the command was given
        "candidate": provenance.get("candidate"),
        "engine_version": results.get("engine_version"),
        # 3d rows made before the field existed used the first 3d model (params.MODEL_3D_VERSION)
        "model_3d_version": results.get("model_3d_version", 1 if "3d" in results["profiles"] else None),
        "profiles": {name: _profile_summary(p, results_path.parent / f"trials_{name}.csv")
                     for name, p in results["profiles"].items()},
        "fig13_phases": results.get("fig13", {}).get("phases"),
        "fig15": results.get("fig15", {}),
        "selected": results.get("selection", {}).get("chosen"),
        # the profile its network evolved in (postevaluate.py writes it when not fast)
        "evolved_in": results.get("evolved_in", REPRODUCTION_PROFILE),
        "rank": results.get("selection", {}).get("rank", "fitness"),  # posts before --rank ranked by F
    }


def _profile_summary(profile: dict, trials_csv: Path) -> dict:
    """What the report keeps of one profile's results; `all_phases` counted from the trials
    CSV only where results.json lacks it."""
    kept = {k: v for k, v in profile.items()
            if k in ("trials", "mean_fitness", "fitness_se", "success_rate", "diverged", "phases", "all_phases", "swarmbot")}
    if "all_phases" not in kept:
        kept["all_phases"] = _all_phases(trials_csv)
    return kept


def _all_phases(trials_csv: Path) -> float | None:
    """The share of a post-evaluation's trials that show all four phases, from its per-trial
    CSV, for results.json files written before they held it ("all_phases", 2026-12-18);
    None without the CSV or its phase columns."""
    try:
        with open(trials_csv, newline="") as stream:
            rows = list(csv.DictReader(stream))
        return float(np.mean([all(row[phase] == "1" for phase in PHASES) for row in rows])) if rows else None
    except (OSError, KeyError):
        return None


def _disassembly_cell(post: dict | None) -> str:
    """The paper-vs-ours cell for disassembly: Fig. 15's trial ('yes', 'no' or 'not tested'
    when the s-bots never reached the second high area connected) and, where measured, how
    many of the fresh trials in Fig. 14's corridor reached that area and disassembled there."""
    from sbot_drake.experiment2.postevaluate import corridor_disassembly_counts, disassembly_verdict

    if not post or not post.get("fig15"):
        return "-"
    fig15 = post["fig15"]
    cell = f"Fig. 15: {disassembly_verdict(fig15)}"
    many = fig15.get("trials")
    if many:
        cell += f"; in Fig. 14's corridor, {corridor_disassembly_counts(many)}"
    return cell


def _methods_at_equal_generations(report: Report, histories: dict) -> list[dict]:
    """Best fitness per method after the same number of generations (the smallest number
    every run of both methods with that seed has finished)."""
    rows = []
    for ga in report.by_method("ga"):
        for es in report.by_method("cmaes"):
            if es.seed != ga.seed or es.profile != ga.profile:
                continue
            g = min(ga.generations_done, es.generations_done)
            rows.append({"seed": ga.seed, "profile": ga.profile, "generations": g,
                         "ga_best": float(np.max(histories[ga.folder].best[:g])),
                         "cmaes_best": float(np.max(histories[es.folder].best[:g]))})
    return rows


def _fmt(value, digits=3) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def _percent(value) -> str:
    return "-" if value is None else f"{value:.0%}"


def render_markdown(report: Report, comparison: list[dict]) -> str:
    """report.md: the runs, paper vs ours, post-evaluations and transfer, GA vs CMA-ES."""
    lines = ["# Experiment 2 across runs", "",
             "Written by `sbot-drake report-ctrnn` from the run folders' `fitness.csv` and the post-evaluations'",
             "`results.json`; fitness F (Eq. 4) of the best genotype on its 5 evaluation trials unless marked",
             "\"fresh\" (the post-evaluation's new trials).", ""]
    lines += ["## Runs", "",
              "| method | seed | evolved in | generations | best F (generation) | last best F | last mean F | "
              "post-evaluated (generation) | fresh F, own profile | success, own profile | verdict |",
              "|---|---|---|---|---|---|---|---|---|---|---|"]
    for run in report.runs:
        own = (run.post or {}).get("profiles", {}).get(run.profile, {})
        lines.append(
            f"| {run.method} | {run.seed} | {run.profile} | {run.generations_done} / {run.generations_planned} | "
            f"{run.best_ever:.3f} ({run.best_ever_generation}) | {run.last_best:.3f} | {run.last_mean:.4f} | "
            f"{_post_label(run.post)} | "
            f"{_fmt(own.get('mean_fitness'))} | {_percent(own.get('success_rate'))} | {run.verdict} |")
    lines += [""]
    for method, profile in _lines_of_runs(report):
        runs = [run for run in report.by_method(method) if run.profile == profile]
        successful = sum(run.verdict == "successful" for run in runs)
        decided = sum(run.verdict in ("successful", "unsuccessful") for run in runs)
        so_far = sum(run.verdict == UNSUCCESSFUL_SO_FAR for run in runs)
        lines.append(f"- {method} in {profile}: {len(runs)} run(s), {sum(r.generations_done for r in runs)} generations in all; "
                     f"successful {successful} of {decided} decided (>= {MIN_SUCCESS_TRIALS} fresh trials), "
                     f"{len(runs) - decided} not decided ({so_far} of them unsuccessful so far: generations to go, "
                     "or post-evaluated before the last).")
    if report.started:
        lines.append("- started, no generation finished yet (not in the tables): "
                     + ", ".join(f"`{folder}`" for folder in report.started) + ".")
    lines += [""]
    best = _best_post_evaluated(report)
    lines += ["## Paper vs ours", "", f"Our GA runs in {REPRODUCTION_PROFILE}, the reproduction's profile.", "",
              "| | paper (Sec. 5.2, Fig. 12-15) | ours |", "|---|---|---|"]
    ga = [run for run in report.by_method("ga") if run.profile == REPRODUCTION_PROFILE]
    lines.append(f"| runs x generations | {PAPER['runs']} x {PAPER['generations']} | "
                 + (", ".join(f"run {r.seed}: {r.generations_done}" for r in ga) or "none") + " (GA) |")
    decided = [r for r in ga if r.verdict in ("successful", "unsuccessful")]
    lines.append(f"| successful runs | {PAPER['successful_runs']} of {PAPER['runs']} | "
                 f"{sum(r.verdict == 'successful' for r in decided)} of {len(decided)} decided; "
                 + "; ".join(f"run {r.seed}: {r.verdict}" for r in ga) + " |")
    lines.append("| best fitness | plotted in Fig. 12, not given in the text | "
                 + (", ".join(f"run {r.seed}: {r.best_ever:.3f} (5 trials, generation {r.best_ever_generation})"
                              for r in ga) or "-")
                 + (f"; fresh, fast: {best.post['profiles'][REPRODUCTION_PROFILE]['mean_fitness']:.3f} "
                    f"({best.post['profiles'][REPRODUCTION_PROFILE]['trials']} trials)" if best else "") + " |")
    for phase in PHASES:
        ours = "-"
        if best:
            share = best.post["profiles"].get(REPRODUCTION_PROFILE, {}).get("phases", {}).get(phase)
            in_fig13 = (best.post.get("fig13_phases") or {}).get(phase)
            ours = f"{_percent(share)} of fresh trials; Fig. 13: {'yes' if in_fig13 else 'no'}"
        lines.append(f"| {phase.replace('_', ' ')} (best group) | yes (Fig. 13) | {ours} |")
    repertoire = best.post["profiles"].get(REPRODUCTION_PROFILE, {}).get("all_phases") if best else None
    lines.append("| all four phases in one trial (best group) | yes (Fig. 13) | "
                 + (f"{_percent(repertoire)} of fresh trials; Fig. 13: "
                    f"{'yes' if all((best.post.get('fig13_phases') or {}).get(p) for p in PHASES) else 'no'}"
                    if best else "-") + " |")
    lines.append(f"| disassembly when it is hot again | yes (Fig. 15) | {_disassembly_cell(best.post if best else None)} |")
    examples = fig12_examples(report)
    lines += ["", "Fig. 12: " + ("; ".join(f"{kind} run `fig12_{kind}.png` ({_run_label(run.method, run.seed, run.profile, words=True)}: {run.verdict})"
                                          for kind, run in examples.items()) or "no run has a decided verdict yet")
              + "; every run's best fitness: `fig12_runs.png`."]
    if best:
        chosen = f" ({best.post['selected']}, {_chosen_by(best.post)})" if best.post.get("selected") else ""
        lines += ["", f"Ours: the best post-evaluated genotype, run {best.seed} ({best.method}) generation "
                      f"{best.post['generation']}{chosen}, `{best.post['folder']}`."]
    if any(run.post for run in report.runs):
        lines += ["", "## Post-evaluations and transfer (fresh trials per profile; a run's own profile is the one "
                  "it evolved in, the others are transfer)", "",
                  "| run | generation | profile | trials | mean F (standard error) | success | diverged | "
                  + " | ".join(phase.replace("_", " ") for phase in PHASES) + f" | all four | {SWARMBOT_HEADER} |",
                  "|---|---|---|---|---|---|---|" + "---|" * (len(PHASES) + 2)]
        for run in report.runs:
            for name, p in (run.post or {}).get("profiles", {}).items():
                lines.append(f"| {_run_label(run.method, run.seed, run.profile)} | {run.post['generation']} | "
                             f"{_profile_label(name, run.post)} | {_profile_cells(p)} |")
        for transfer in report.transfers:
            for name, p in transfer["profiles"].items():
                lines.append(f"| {_run_label(transfer['method'], transfer['seed'], transfer['profile'])} | {transfer['generation']} | "
                             f"{_profile_label(name, transfer)}, `{transfer['folder']}` | {_profile_cells(p)} |")
    if report.others:
        lines += ["", "## Post-evaluations of networks from outside these runs", "",
                  "| folder | network | engine version of the post-evaluation | profile | trials | mean F (standard error) "
                  "| success | diverged | " + " | ".join(phase.replace("_", " ") for phase in PHASES)
                  + f" | all four | {SWARMBOT_HEADER} |",
                  "|---|---|---|---|---|---|---|---|" + "---|" * (len(PHASES) + 2)]
        for other in report.others:
            chosen = f", {_chosen_by(other)}" if other.get("selected") else ""
            network = f"`{other['genotype']}`" + (f" ({other['candidate']}{chosen})" if other.get("candidate") else "")
            if other.get("evolved_in", REPRODUCTION_PROFILE) != REPRODUCTION_PROFILE:
                network += f", evolved in {other['evolved_in']}"
            for name, p in other["profiles"].items():
                lines.append(f"| `{other['folder']}` | {network} | {other['engine_version'] or '-'} | "
                             f"{_profile_label(name, other)} | "
                             f"{_profile_cells(p)} |")
        lines += [""] + [f"- `{other['folder']}`, disassembly: {_disassembly_cell(other)}." for other in report.others]
    if comparison:
        lines += ["", "## GA and CMA-ES after the same number of generations (same trials per generation)", "",
                  "| seed | evolved in | generations | GA best F | CMA-ES best F |", "|---|---|---|---|---|"]
        lines += [f"| {row['seed']} | {row['profile']} | {row['generations']} | {row['ga_best']:.3f} | {row['cmaes_best']:.3f} |"
                  for row in comparison]
    return "\n".join(lines) + "\n"


SWARMBOT_HEADER = "swarm-bot of three: speed, moving, treel axis off x (median)"


def _profile_label(name: str, post: dict) -> str:
    """A profile's name; for 3d with the version of the 3d model it ran (params.MODEL_3D_VERSION;
    `post` a _post_summary, which supplies the version of older results)."""
    return f"3d (model {post['model_3d_version']})" if name == "3d" else name


def _profile_cells(p: dict) -> str:
    """One profile's post-evaluation as table cells: trials, mean F (standard error), success,
    diverged, the share of trials showing each phase and all four, and how its swarm-bots of three move
    ('-' for post-evaluations made before it was recorded)."""
    se = f" ({p['fitness_se']:.3f})" if "fitness_se" in p else ""
    return (f"{p['trials']} | {p['mean_fitness']:.3f}{se} | {_percent(p['success_rate'])} | {p['diverged']} | "
            + " | ".join(_percent(p["phases"].get(phase)) for phase in PHASES)
            + f" | {_percent(p.get('all_phases'))} | {_swarmbot_cell(p.get('swarmbot'))}")


def _swarmbot_cell(swarmbot: dict | None) -> str:
    if swarmbot is None:
        return "-"
    if not swarmbot.get("cycles"):
        return "none formed"
    return (f"{100 * swarmbot['mean_speed']:.1f} cm/s, {_percent(swarmbot['moving_share'])} of its cycles, "
            f"{swarmbot['axis_median_deg']:.0f} deg ({swarmbot['trials']} trials)")


def _best_post_evaluated(report: Report) -> RunSummary | None:
    """The reproduction's best network: of the runs in fast, the highest fresh mean F in fast."""
    fast = REPRODUCTION_PROFILE
    evaluated = [run for run in report.runs if run.profile == fast and run.post and fast in run.post["profiles"]]
    return max(evaluated, key=lambda run: run.post["profiles"][fast]["mean_fitness"], default=None)


def _lines_of_runs(report: Report) -> list[tuple[str, str]]:
    """(method, profile) of the report's runs: GA before CMA-ES, fast before the others."""
    found = {(run.method, run.profile) for run in report.runs}
    return sorted(found, key=lambda line: (line[0] != "ga", line[1] != REPRODUCTION_PROFILE, line))


def _run_label(method: str, seed: int, profile: str, words: bool = False) -> str:
    """'ga 1' ('ga run 1' with `words`), with ' (evolved in fast-wheels)' for a run outside
    the reproduction's profile."""
    return f"{method} {'run ' if words else ''}{seed}" + ("" if profile == REPRODUCTION_PROFILE else f" (evolved in {profile})")


def plot_runs(report: Report, histories: dict, path: Path) -> Path:
    """Best fitness per generation of every run (solid: GA, dashed: CMA-ES)."""
    from sbot_drake.experiment2.figures import _figure

    figure = _figure()
    axes = figure.add_subplot()
    for run in report.runs:
        history = histories[run.folder]
        axes.plot(history.generation, history.best, linestyle="-" if run.method == "ga" else "--",
                  label=_run_label(run.method, run.seed, run.profile, words=True))
    axes.set_xlabel("generation")
    axes.set_ylabel("best fitness F (5 trials)")
    axes.set_title("Experiment 2: best fitness per generation, every run")
    axes.grid(True, alpha=0.3)
    axes.legend(loc="best", fontsize="small")
    figure.tight_layout()
    figure.savefig(path, format="png")
    return path


def write_report(run_parents, out_dir, post_dirs=()) -> dict:
    """report.json, report.md and fig12_runs.png in `out_dir` (see the module docstring)."""
    report, histories = build_report(run_parents, post_dirs)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    comparison = _methods_at_equal_generations(report, histories)
    data = {"paper": {**PAPER, "phases": list(PHASES)}, "success_rate": SUCCESS_RATE,
            "min_success_trials": MIN_SUCCESS_TRIALS, "runs": [asdict(run) for run in report.runs],
            "ga_vs_cmaes": comparison, "other_post_evaluations": report.others, "transfer_post_evaluations": report.transfers,
            "started_runs": report.started}
    atomic_write_text(out / "report.json", json.dumps(data, indent=1) + "\n")
    atomic_write_text(out / "report.md", render_markdown(report, comparison))
    plot_runs(report, histories, out / "fig12_runs.png")
    for kind, run in fig12_examples(report).items():
        plot_fig12(histories[run.folder], out / f"fig12_{kind}.png",
                   title=f"Fig. 12, {run.verdict} run: {_run_label(run.method, run.seed, run.profile, words=True)}, "
                         f"generations 0-{run.generations_done - 1}")
    return data


def fig12_examples(report: Report) -> dict:
    """The runs that Fig. 12 shows: the successful run with the best fitness and the
    unsuccessful run that ran longest (runs with a measured verdict; runs in fast first, then
    a decided verdict before "unsuccessful so far", then GA runs before CMA-ES's; the
    longest "unsuccessful so far" stands in while no run has finished unsuccessful)."""
    examples = {}
    for kind, verdicts, key in (("successful", ("successful",), lambda r: r.best_ever),
                                ("unsuccessful", ("unsuccessful", UNSUCCESSFUL_SO_FAR), lambda r: r.generations_done)):
        runs = sorted((r for r in report.runs if r.verdict in verdicts),
                      key=lambda r: (r.profile != REPRODUCTION_PROFILE, verdicts.index(r.verdict), r.method != "ga", -key(r)))
        if runs:
            examples[kind] = runs[0]
    return examples
