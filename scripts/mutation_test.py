"""Mutation testing: plant small plausible bugs one at a time in a temporary
copy of the repository, run the tests that should catch each, and write docs/testing.md.

The mutated modules: every module with behaviour a user relies on. In deck_env, the sea's
synthesis, spreading and roll damping; the touchdown solver and classifier, the wave-off, the
approach as flown and its dispersion; the env's step, the observer and observation, the decision
grid and table keys, the replay, the records and their splits, the rotorcraft's physics and env,
the motion-file loaders, the forecast sources and the cache key. In predictor, the interval and
verdict rules, conformal intervals (their use check and adaptive scale), per-lead shrinkage, the
AR and the sine engine. In agents, the evaluation and its pairing, the statistics, the threshold,
risk-aware, Energy Index and oracle agents, the registry, policy and SB3 training and selection,
the safe SB3 loader, the Ray engine, the report verdicts and the CLI's argument checks.

    python scripts/mutation_test.py                    # every mutation, writes docs/testing.md
    python scripts/mutation_test.py --list             # the mutations, nothing run
    python scripts/mutation_test.py --only td-sink-ge,boot-level-90   # a subset, no report

A mutation is ``(file, exact source snippet, replacement, test selection)``. The snippet must
occur exactly once in its file (checked for every mutation before anything runs). Each run
copies the working tree (uncommitted changes included) to a temporary directory once, then for
each mutation writes the mutated file there, runs ``pytest -x`` on the selection with a timeout,
and restores the file. The working tree is never written, except the report.

Verdicts: *killed* (pytest exit 1: a test failed; or 2: collection failed, e.g. the mutant does
not import), *timeout* (counted as killed: the tests could not pass), *survived* (exit 0: every
selected test passed), *error* (any other exit: bad selection; not counted). Before the
mutations, every distinct selection runs on the unmutated copy and must pass.

Isolation: ``PYTHONDONTWRITEBYTECODE=1`` (a same-size mutant written within the same second must
never be served from a stale ``.pyc``), a fresh ``DECK_LANDING_CACHE`` per run (forecasts computed
by a mutant must not reach a later run or the user's cache), and the pytest cache disabled. The
harness needs no network and runs one mutation at a time (the machine's two cores are
shared); ``--jobs N`` runs N at once, each on its own copy of the tree, its baselines
measured the same way. Every selection runs in one pytest process (``-p no:xdist``) and
includes the tests marked slow (``DECK_LANDING_RUN_SLOW=1``).

Not in CI (about an hour serially, less with ``--jobs 2``); ``tests/test_mutation_harness.py``
tests the mutation-application logic and that every snippet below still applies.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import dataclasses
import datetime
import functools
import os
import queue
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]
DEFAULT_REPORT = REPO / "docs" / "testing.md"
#: Never copied into the temporary repository (VCS, environments, caches, build output).
COPY_IGNORE = (".git", ".venv", "__pycache__", "*.pyc", ".pytest_cache", ".ruff_cache",
               ".hypothesis", "*.egg-info", "build", "dist", "runs", "out",
               ".deck_landing_cache")


@dataclasses.dataclass(frozen=True)
class Mutation:
    """One planted bug: replace the exact ``snippet`` of ``file`` by ``replacement``."""

    id: str
    file: str  # relative to the repository root
    snippet: str
    replacement: str
    tests: tuple[str, ...]  # pytest selection (paths or node ids, relative to the root)
    description: str
    #: what was found out about the mutant if it survives (shown in the report's survivors)
    note: str = ""


@dataclasses.dataclass(frozen=True)
class Outcome:
    """What the tests said about one mutation."""

    mutation: Mutation
    verdict: str  # "killed", "timeout", "survived" or "error"
    returncode: int | None
    seconds: float
    detail: str = ""  # the first failing test, or the tail of pytest's output

    @property
    def killed(self) -> bool:
        return self.verdict in ("killed", "timeout")


# -- the mutations ------------------------------------------------------------------------------

#: The env tests that exercise the touchdown and the wave-off (the former test_outcomes.py):
#: the rest of test_env.py (API, spaces, checkers) cannot kill a physics mutation and is slow.
ENV_OUTCOME_TESTS = tuple(f"tests/deck_env/test_env.py::{name}" for name in (
    "test_each_outcome_from_a_constructed_record",
    "test_flying_steps_have_no_outcome_and_zero_reward",
    "test_short_touchdown_with_clearance_is_a_one_wire_trap",
    "test_wave_off_manoeuvre_by_hand_on_a_still_deck", "test_wave_off_window_ends_at_the_ramp",
    "test_late_wave_off_in_a_rising_deck_is_unsafe_an_early_one_never",
    "test_configurable_wave_off_cutoff", "test_pattern_after_wave_off_and_bolter",
    "test_pattern_time_drawn_from_range_on_the_grid", "test_budget_exhausted_terminates",
    "test_record_wraps_instead_of_truncating", "test_reset_options_are_checked",
    "test_approach_n_is_the_same_whatever_was_decided_before",
    "test_next_approach_start_wraps_over_the_starts",
    "test_calibration_outcome_table_api",
    "test_a_spike_in_the_measured_deck_changes_the_observation_not_the_outcome",
    "test_sensor_noise_off_reproduces_the_noise_free_observations_exactly",
    "test_every_approach_draws_its_own_tracking_error_from_the_envs_generator",
    "test_the_realised_ramp_clearance_is_observed_only_once_the_ramp_is_passed"))
TOUCHDOWN_TESTS = ("tests/deck_env/test_touchdown.py", *ENV_OUTCOME_TESTS)
INTERVAL_TESTS = ("tests/predictor/_lib/test_intervals.py", "tests/agents/test_stats.py")
STATS_TESTS = ("tests/agents/test_stats.py", "tests/agents/test_evaluation.py")
EVALUATION_TESTS = ("tests/agents/test_stats.py", "tests/agents/test_evaluation.py")
SINE_TESTS = ("tests/predictor/test_sine_summation.py", "tests/predictor/test_fast_fit.py",
              "tests/predictor/test_base.py")
AGENT_TESTS = ("tests/agents/test_baselines.py",)
WAVE_OFF_TESTS = TOUCHDOWN_TESTS
FLIGHT_TESTS = ("tests/deck_env/test_flight.py", *ENV_OUTCOME_TESTS,
                "tests/deck_env/test_calibration.py")
DISPERSION_TESTS = FLIGHT_TESTS
VERDICT_TESTS = ("tests/agents/benchmark/test_verdicts.py",)
LIB_VERDICT_TESTS = ("tests/predictor/_lib/test_verdicts.py",)
CONFORMAL_TESTS = ("tests/predictor/test_conformal.py",)
SHRINK_TESTS = ("tests/predictor/test_shrinkage.py",)
AR_TESTS = ("tests/predictor/test_ar.py",)
SEA_TESTS = ("tests/deck_env/motion/test_seas.py",)
CACHE_TESTS = ("tests/deck_env/forecasts/test_cache.py", "tests/deck_env/forecasts/test_tables.py",
               "tests/deck_env/forecasts/test_cache.py")


def _m(id: str, file: str, snippet: str, replacement: str, tests: tuple[str, ...],
       description: str, note: str = "") -> Mutation:
    return Mutation(id, file, snippet, replacement, tests, description, note)


TD, IV, ST, EV = ("deck_env/touchdown.py", "predictor/_lib/intervals.py", "agents/stats.py",
                  "agents/evaluation.py")
SS, FF, BL = "predictor/sine_summation.py", "predictor/_fast_fit.py", "agents/baselines.py"
FL, AP = "deck_env/flight.py", "deck_env/approach.py"
RCP = "deck_env/rotorcraft/physics.py"
#: The rotorcraft env's tests of each landing outcome on a constructed record.
RC_OUTCOME_TESTS = (
    "tests/deck_env/rotorcraft/test_env.py::test_each_landing_outcome_from_a_constructed_record",)
VDL = "predictor/_lib/verdicts.py"
CFF = "predictor/conformal/_fitting.py"
VD, CF, SH, ARF = ("agents/benchmark/verdicts.py", "predictor/conformal/_tables.py",
                   "predictor/shrinkage.py", "predictor/ar.py")
ARG = "predictor/_ar_guard.py"
CA, SRC, GR, DS = ("deck_env/forecasts/cache.py", "deck_env/forecasts/sources.py",
                   "deck_env/grid.py", "deck_env/forecasts/shrinkage.py")

#: classify's attitude rule (two lines), part of a precedence mutation's snippet
_ATTITUDE_RULE = ("    codes[(np.abs(td.roll) > limits.max_roll) | (np.abs(td.pitch) > "
                  "limits.max_pitch)] = (\n        ATTITUDE_EXCEEDED\n    )\n")

SY, SEAS, RESP = ("deck_env/motion/synthesis.py", "deck_env/motion/seas.py",
                  "deck_env/motion/response.py")

#: helper B (issue 26): the agents' selections, each the smallest set that kills its mutants
AG_POLICY_SELECT = ("tests/agents/test_policy.py::"
                    "test_the_returned_policy_is_the_selected_checkpoint_not_the_last",)
AG_POLICY_FIXTURE = ("tests/agents/test_policy.py::test_selection_is_made_on_the_validation_split",)
AG_POLICY_ARGS = ("tests/agents/test_policy.py::test_train_policy_refuses_the_settings_it_owns",)
AG_SB3_EVAL = ("tests/agents/test_policy.py::test_sb3_train_evaluates_on_the_validation_split",)
AG_SB3_TMP = ("tests/agents/test_sb3.py::test_training_writes_nothing_under_the_temp_folder",)
AG_SB3_AGREE = ("tests/agents/test_sb3_zip.py::"
                "test_with_a_config_env_id_env_kwargs_and_algo_must_agree",)
AG_SB3_KWARGS = ("tests/agents/test_sb3_zip.py::"
                 "test_env_kwargs_given_to_load_must_equal_the_configs",)
AG_ZIP_TWICE = ("tests/agents/test_sb3_zip.py::test_a_zip_holding_a_member_twice_is_refused",)
AG_ZIP_DUNDER = ("tests/agents/test_sb3_zip.py::test_a_dunder_data_entry_is_refused",)
AG_ZIP_TYPE = ("tests/agents/test_sb3_zip.py::test_entry_recorded_with_another_type_is_refused",)
AG_ZIP_BUFFER = ("tests/agents/test_sb3_zip.py::"
                 "test_a_buffer_class_from_another_module_is_refused",)
AG_ZIP_DEPTH = ("tests/agents/test_sb3_zip.py::test_json_nested_to_the_limit_still_reads",)
AG_ZIP_PATHS = ("tests/agents/test_sb3_zip.py::"
                "test_a_model_config_naming_files_or_code_is_refused",)
AG_MAKE = ("tests/agents/test_registry.py::test_make_agent_passes_each_agents_settings_on",)
AG_PLUGIN = ("tests/agents/test_registry.py::"
             "test_a_plugin_agent_is_checked_and_wrapped_unless_complete",)
AG_ORACLE = ("tests/agents/test_oracle.py",)
AG_RISK = ("tests/agents/test_risk_aware.py::test_rule_on_constructed_observations",
           "tests/agents/test_risk_aware.py::test_the_rule_at_its_edges")
AG_ENERGY = ("tests/agents/test_energy_index.py",)
AG_PAIRED = ("tests/agents/test_evaluation.py::test_a_paired_difference_needs_the_same_seeds",)
AG_SEEDS = ("tests/agents/test_evaluation.py::test_n_episodes_never_exceeds_the_seeds_given",)
AG_WORKER_ENVS = ("tests/agents/benchmark/test_ray_engine.py::"
                  "test_a_workers_env_cache_keeps_two_predictors_apart",)
AG_RAY_UNITS = ("tests/agents/benchmark/test_ray_engine.py::test_worker_paths_and_seeds",)
AG_REPORTS = ("tests/agents/benchmark/test_reports.py",)
AG_RC_TARGETS = ("tests/agents/benchmark/test_rotorcraft.py::"
                 "test_the_separation_targets_from_constructed_costs",)
AG_CLI_CHECKS = ("tests/agents/commands/test_decisions.py::"
                 "test_the_argument_checks_at_their_edges",)
PT, S3, ZP, RG = ("agents/policy_training.py", "agents/sb3.py", "agents/sb3_zip.py",
                  "agents/registry.py")
RA, EI, OR, RT = ("agents/risk_aware.py", "agents/energy_index.py", "agents/oracle.py",
                  "agents/benchmark/ray_trials.py")
RE, RP, DC = "agents/benchmark/ray_engine.py", "agents/benchmark/reports.py", \
    "agents/benchmark/decisions.py"

#: issue 26, deck_env (helper A): each mutation's selection is the few tests that kill it.
DE_ENV, DE_OBSERVER, DE_RECORDS = "deck_env/env.py", "deck_env/observer.py", "deck_env/records.py"
DE_VALID = "deck_env/motion/_validation.py"
_DE_T = "tests/deck_env/test_env.py::"
DE_CUTOFF_TESTS = (f"{_DE_T}test_configurable_wave_off_cutoff",)
DE_MASK_TESTS = (f"{_DE_T}test_no_second_wave_off_is_offered_or_reported_while_one_flies",)
DE_IN_PROGRESS_TESTS = DE_MASK_TESTS
DE_BUDGET_TESTS = (f"{_DE_T}test_budget_exhausted_terminates",)
DE_OUTCOME_TESTS = (f"{_DE_T}test_each_outcome_from_a_constructed_record",)
DE_TRAP_TESTS = (f"{_DE_T}test_each_outcome_from_a_constructed_record[trap]",)
DE_LATE_WAVE_OFF_TESTS = (
    f"{_DE_T}test_late_wave_off_in_a_rising_deck_is_unsafe_an_early_one_never",)
DE_WAVE_OFF_HAND_TESTS = (f"{_DE_T}test_wave_off_manoeuvre_by_hand_on_a_still_deck",)
DE_FLYING_TESTS = (f"{_DE_T}test_flying_steps_have_no_outcome_and_zero_reward",)
DE_PATTERN_TESTS = (f"{_DE_T}test_pattern_after_wave_off_and_bolter",)
DE_CRN_TESTS = (f"{_DE_T}test_approach_n_is_the_same_whatever_was_decided_before",)
DE_WRAP_TESTS = (f"{_DE_T}test_next_approach_start_wraps_over_the_starts",)
DE_ACTION_TESTS = ("tests/deck_env/test_config.py::test_other_actions_are_a_clear_error[True]",)
DE_EDGE_TESTS = (f"{_DE_T}test_records_just_long_enough_run_an_episode",)
DE_RESET_TESTS = (f"{_DE_T}test_reset_options_are_checked",)
DE_DETERMINISM_TESTS = (f"{_DE_T}test_determinism_same_seed_same_trajectory[oracle]",)
DE_CLEARANCE_TESTS = (
    f"{_DE_T}test_the_realised_ramp_clearance_is_observed_only_once_the_ramp_is_passed[none]",)
DE_DEVIATION_TESTS = ("tests/deck_env/test_observer.py",)
DE_DECK_NOW_TESTS = (f"{_DE_T}test_the_deck_state_observed_is_the_measured_one_at_the_step",)
DE_LIVE_TESTS = (f"{_DE_T}test_live_mode_runs_and_matches_the_truth_for_a_stateless_predictor",)
DE_KEY_TESTS = ("tests/deck_env/test_grid.py",)
DE_SOURCE_TESTS = ("tests/deck_env/forecasts/test_sources.py::"
                   "test_a_user_predictors_identity_holds_its_class_and_parameters",)
DE_SPLIT_TESTS = ("tests/deck_env/test_records.py::test_splits_definition",
                  "tests/deck_env/test_records.py::"
                  "test_synthetic_validation_and_test_splits_are_six_realizations_each")
DE_STORE_TESTS = ("tests/deck_env/test_records.py::"
                  "test_each_sea_model_and_realization_has_its_own_cached_record",)
DE_RC_PHYSICS = ("tests/deck_env/rotorcraft/test_physics.py",)
DE_RC_ENV, _DE_RC = "deck_env/rotorcraft/env.py", "tests/deck_env/rotorcraft/test_env.py::"
DE_UNIT_TESTS = ("tests/deck_env/motion/test_io.py::test_ft_to_m_and_rad_to_deg_values",)
DE_GAP_TESTS = ("tests/deck_env/motion/test_io.py::test_gap_bound_default_and_argument",)
DE_NOMINAL_TESTS = ("tests/deck_env/motion/test_io.py::"
                    "test_the_nominal_rate_leaves_bridged_gaps_out",)
DE_SNAP_TESTS = ("tests/deck_env/motion/test_io.py::"
                 "test_a_jittered_first_timestamp_is_snapped_onto_the_grid_of_the_others",)

MUTATIONS: tuple[Mutation, ...] = (
    # deck_env/motion: the short-crested sea ------------------------------------------------
    _m("synth-blas-sums", SY,
       '    return np.einsum("ij,kj->ik", a, np.ascontiguousarray(b.T), optimize=False)',
       "    return a @ b", ("tests/deck_env/motion/test_synthesis.py::"
                            "test_same_bits_under_any_blas_thread_count",),
       "synthesis: the wave components summed by BLAS (the record's bits follow its thread "
       "count)", "killed only where numpy's BLAS can run 2 threads"),
    _m("sea-track-sign", SY, "- np.multiply.outer(bx, k * np.cos(beta))",
       "+ np.multiply.outer(bx, k * np.cos(beta))", SEA_TESTS,
       "short-crested synthesis: the ship's track enters the encounter phase with the wrong "
       "sign along X (encounter frequencies of a ship going astern)"),
    _m("sea-response-not-interpolated", SY,
       "np.multiply(buf[:span, :2 * N], frac, out=buf[:span, 2 * N:])",
       "np.multiply(buf[:span, :2 * N], 0.0 * frac, out=buf[:span, 2 * N:])", SEA_TESTS,
       "short-crested synthesis: the responses held constant over each wander chunk (the "
       "motion jumps at every chunk edge)"),
    _m("sea-mitsuyasu-exponent", SEAS, "np.where(r <= 1.0, r**5, r**-2.5)",
       "np.where(r <= 1.0, r**2, r**-2.5)", SEA_TESTS,
       "Mitsuyasu spreading: the exponent below the peak 2 instead of 5"),
    _m("sea-linearisation-constant", RESP, "math.sqrt(8.0 / math.pi) * roll_rate_rms",
       "math.sqrt(2.0 / math.pi) * roll_rate_rms", SEA_TESTS,
       "stochastic linearisation: sqrt(2/pi) instead of sqrt(8/pi) (the mean of |x| instead of "
       "E[x|x|x] / E[x^2] for a Gaussian rate)"),
    _m("sea-roll-damping-ignored", RESP,
       "B44_response = B44 if roll_damping is None else", "B44_response = B44 if True else",
       SEA_TESTS, "transfer_functions: the equivalent roll damping ratio ignored"),
    # deck_env/touchdown.py: classification --------------------------------------------------
    _m("td-no-contact-bolter", TD, "    codes[~td.contact] = BOLTER\n", "", TOUCHDOWN_TESTS,
       "classify: the 'no contact -> bolter' rule dropped"),
    _m("td-precedence-hard-short", TD,
       "    codes[td.sink_rate > limits.max_sink_rate] = HARD_LANDING\n",
       "    codes[td.sink_rate > limits.max_sink_rate] = HARD_LANDING\n"
       "    codes[td.touchdown_x < -limits.zone_x_max] = TRAP\n",
       TOUCHDOWN_TESTS,
       "classify: the short touchdown's 1-wire-trap rule applied after the limits (a hard "
       "short touchdown counted a trap)"),
    _m("td-short-ramp-strike", TD,
       "    codes[strike] = RAMP_STRIKE\n",
       "    codes[strike] = RAMP_STRIKE\n"
       "    codes[td.touchdown_x < -limits.zone_x_max] = RAMP_STRIKE\n",
       TOUCHDOWN_TESTS,
       "classify: the old rule back: a touchdown short of the first wire is a ramp strike "
       "although the hook cleared the ramp"),
    _m("td-precedence-hard-long", TD,
       "    codes[td.touchdown_x > limits.zone_x_max] = BOLTER\n" + _ATTITUDE_RULE +
       "    codes[td.sink_rate > limits.max_sink_rate] = HARD_LANDING\n",
       _ATTITUDE_RULE +
       "    codes[td.sink_rate > limits.max_sink_rate] = HARD_LANDING\n"
       "    codes[td.touchdown_x > limits.zone_x_max] = BOLTER\n",
       TOUCHDOWN_TESTS,
       "classify: the long-touchdown bolter rule applied after the limits (a hard landing or "
       "an attitude exceedance past the last wire counted a bolter)"),
    _m("td-precedence-ramp-contact", TD,
       "    codes[~td.contact] = BOLTER\n    codes[low_clear] = LOW_RAMP_CLEARANCE\n",
       "    codes[low_clear] = LOW_RAMP_CLEARANCE\n    codes[~td.contact] = BOLTER\n",
       TOUCHDOWN_TESTS,
       "classify: 'no contact' beats a low ramp clearance (a pass under 10 ft that flew on "
       "counted a bolter)"),
    _m("td-10ft-rule-dropped", TD, "    codes[low_clear] = LOW_RAMP_CLEARANCE\n", "",
       TOUCHDOWN_TESTS,
       "classify: the 10 ft rule dropped (a pass under the LSO minimum that does not strike "
       "judged by the later rules)"),
    _m("td-strike-at-the-minimum", TD, "        strike = td.ramp_clearance < 0.0\n",
       "        strike = td.ramp_clearance < limits.min_ramp_clearance\n", TOUCHDOWN_TESTS,
       "classify: every pass under 10 ft a ramp strike (the 10 ft rule and the strike "
       "confused)"),
    _m("td-ramp-strike-min-clearance", TD,
       "low_clear = td.ramp_clearance < limits.min_ramp_clearance",
       "low_clear = td.min_clearance < limits.min_ramp_clearance", TOUCHDOWN_TESTS,
       "classify: a ramp strike whenever the hook came low anywhere (min_clearance), not only "
       "at the ramp"),
    _m("td-sink-ge", TD, "codes[td.sink_rate > limits.max_sink_rate]",
       "codes[td.sink_rate >= limits.max_sink_rate]", TOUCHDOWN_TESTS,
       "classify: a sink rate exactly at the limit is a hard landing"),
    _m("td-roll-ge", TD, "(np.abs(td.roll) > limits.max_roll)",
       "(np.abs(td.roll) >= limits.max_roll)", TOUCHDOWN_TESTS,
       "classify: a roll exactly at the limit exceeds it"),
    _m("td-long-ge", TD, "codes[td.touchdown_x > limits.zone_x_max] = BOLTER",
       "codes[td.touchdown_x >= limits.zone_x_max] = BOLTER", TOUCHDOWN_TESTS,
       "classify: a touchdown exactly at the zone's forward end is a bolter"),
    _m("td-clearance-le", TD, "low_clear = td.ramp_clearance < limits.min_ramp_clearance",
       "low_clear = td.ramp_clearance <= limits.min_ramp_clearance", TOUCHDOWN_TESTS,
       "classify: a clearance exactly at the minimum is a ramp strike"),
    _m("td-one-sink-ge", TD,
       "    if td.sink_rate[0] > limits.max_sink_rate:\n",
       "    if td.sink_rate[0] >= limits.max_sink_rate:\n", TOUCHDOWN_TESTS,
       "classify (one approach, the env's path): a sink rate exactly at the limit is a hard "
       "landing"),
    _m("td-one-no-contact-dropped", TD,
       "    if not td.contact[0]:\n        return BOLTER\n", "", TOUCHDOWN_TESTS,
       "classify (one approach): the 'no contact -> bolter' rule dropped"),
    # deck_env/touchdown.py: the solver (batch path and the env's one-row path) ---------------
    _m("td-row-gap-slice-start", TD, "    a = max(min(lo, hi - 1) - 1, 0)\n",
       "    a = max(min(lo, hi - 1), 0)\n", TOUCHDOWN_TESTS,
       "solve_touchdown (one row): the gap not computed at the sample before the first "
       "searched one (a contact there is interpolated from a wrong sample)"),
    _m("td-gap-pitch-sign", TD, "z - x * np.sin(np.deg2rad(pitch))",
       "z + x * np.sin(np.deg2rad(pitch))", TOUCHDOWN_TESTS,
       "touchdown_gap: the pitch term of the deck height under the hook sign-flipped"),
    _m("td-batch-pitch-rate", TD,
       "sink_td = touchdown_sink(at(sink), at(vz), x_td, p_td, at(prate))",
       "sink_td = touchdown_sink(at(sink), at(vz))", TOUCHDOWN_TESTS,
       "solve_touchdown (batch): the pitch-rate term of the deck-point velocity lost"),
    _m("td-row-pitch-rate", TD,
       "sink_td = touchdown_sink(approach.sink_rate if sink is None else at(sink), at(vz), "
       "x_td,\n                             p_td, at(prate))",
       "sink_td = touchdown_sink(approach.sink_rate if sink is None else at(sink), at(vz))",
       TOUCHDOWN_TESTS,
       "solve_touchdown (one row, the env's path): the pitch-rate term of the deck-point "
       "velocity lost"),
    _m("td-batch-interpolation", TD,
       "np.where(bracketed, g0 / np.where(denom > 0, denom, 1.0), 1.0)",
       "np.where(bracketed, -g1 / np.where(denom > 0, denom, 1.0), 1.0)", TOUCHDOWN_TESTS,
       "first_contact (the batch solves, fixed-wing and rotorcraft): the contact interpolated "
       "from the wrong end of the bracket"),
    _m("td-row-interpolation", TD,
       "frac = g0 / denom if (contact and i1 > i0 and denom > 0) else 1.0",
       "frac = -g1 / denom if (contact and i1 > i0 and denom > 0) else 1.0", TOUCHDOWN_TESTS,
       "solve_touchdown (one row): the contact interpolated from the wrong end of the bracket"),
    _m("td-batch-clearance-pitch", TD,
       "touchdown_gap(h_r, z_r, ramp_dx, p_r)",
       "touchdown_gap(h_r, z_r, -ramp_dx, p_r)", TOUCHDOWN_TESTS,
       "solve_touchdown (batch): the pitch term of the deck height at the ramp sign-flipped"),
    _m("td-row-clearance-pitch", TD,
       "clearance = touchdown_gap(at_ramp(height), at_ramp(z), ramp_dx, at_ramp(pitch))",
       "clearance = touchdown_gap(at_ramp(height), at_ramp(z), -ramp_dx, at_ramp(pitch))",
       TOUCHDOWN_TESTS,
       "solve_touchdown (one row): the pitch term of the deck height at the ramp sign-flipped"),
    _m("td-batch-sink-sign", TD,
       "sink_td = touchdown_sink(at(sink), at(vz), x_td, p_td, at(prate))",
       "sink_td = 2 * at(sink) - touchdown_sink(at(sink), at(vz), x_td, p_td, at(prate))",
       TOUCHDOWN_TESTS,
       "solve_touchdown (batch): a rising deck lowers the relative sink rate"),
    _m("td-row-sink-path", TD,
       "sink_td = touchdown_sink(approach.sink_rate if sink is None else at(sink), at(vz), x_td,",
       "sink_td = touchdown_sink(approach.sink_rate, at(vz), x_td,", TOUCHDOWN_TESTS,
       "solve_touchdown (one row): the path's own sink rate ignored (always the glideslope's)"),
    _m("td-batch-ramp-gate", TD, "    on_deck = d >= d_r - 1e-12\n",
       "    on_deck = np.ones(d.shape, dtype=bool)\n", TOUCHDOWN_TESTS,
       "solve_touchdown (batch): contact counted on the (non-existent) deck aft of the ramp"),
    _m("td-row-ramp-gate", TD, "lo = int(np.searchsorted(d, d_r - 1e-12, side=\"left\"))",
       "lo = 0", TOUCHDOWN_TESTS,
       "solve_touchdown (one row): contact counted on the (non-existent) deck aft of the ramp"),
    _m("td-batch-search-end", TD, "        on_deck &= searched\n", "", TOUCHDOWN_TESTS,
       "solve_touchdown (batch): contact after the end of the search (d_max) accepted"),
    _m("td-row-search-end", TD,
       "hi = n if d_max is None else int(np.searchsorted(d, d_max + 1e-9, side=\"right\"))",
       "hi = n", TOUCHDOWN_TESTS,
       "solve_touchdown (one row): contact after the end of the search (d_max) accepted"),
    _m("td-batch-min-clearance-ramp", TD,
       "min_clearance = np.fmin(np.where(contact, np.minimum(min_gap, 0.0), min_gap), clearance)",
       "min_clearance = np.where(contact, np.minimum(min_gap, 0.0), min_gap)", TOUCHDOWN_TESTS,
       "min_clearance (batch): the ramp pass left out (only the gaps over the deck)"),
    _m("td-row-min-clearance-ramp", TD,
       "min_clearance = min_gap if np.isnan(clearance) else min(min_gap, clearance)",
       "min_clearance = min_gap", TOUCHDOWN_TESTS,
       "min_clearance (one row): the ramp pass left out (only the gaps over the deck)"),
    _m("td-batch-min-clearance-aft", TD,
       "min_gap = np.where(on_deck, gap, np.inf).min(axis=1)",
       "min_gap = gap.min(axis=1)", TOUCHDOWN_TESTS,
       "min_clearance (batch): gaps aft of the ramp (no deck there) and past the search "
       "counted"),
    # deck_env/touchdown.py: the wave-off manoeuvre's path -----------------------------------
    _m("wo-batch-delay", TD,
       "t0 = np.broadcast_to(np.asarray(d_call, dtype=np.float64), (m,)) + manoeuvre.delay_s",
       "t0 = np.broadcast_to(np.asarray(d_call, dtype=np.float64), (m,))", WAVE_OFF_TESTS,
       "wave_off_path (batch): the reaction delay ignored (the climb starts at the call)"),
    _m("wo-row-delay", TD, "t0 = d_call + manoeuvre.delay_s", "t0 = d_call", WAVE_OFF_TESTS,
       "wave_off_path (one row, the env's path): the reaction delay ignored"),
    _m("wo-batch-accel-half", TD, "climb = u_start * s1 + 0.5 * a * s1 * s1",
       "climb = u_start * s1 + a * s1 * s1", WAVE_OFF_TESTS,
       "wave_off_path (batch): the height gained under acceleration a s^2 instead of a s^2 / 2"),
    _m("wo-row-accel-half", TD, "climb = u0 * s1 + 0.5 * a * s1 * s1",
       "climb = u0 * s1 + a * s1 * s1", WAVE_OFF_TESTS,
       "wave_off_path (one row): the height gained under acceleration a s^2 instead of a s^2 / 2"),
    _m("wo-batch-cap-sign", TD, "s_cap = np.maximum((c - u0) / a, 0.0)[:, None]",
       "s_cap = np.maximum((c + u0) / a, 0.0)[:, None]", WAVE_OFF_TESTS,
       "wave_off_path (batch): the time to the climb cap with the start velocity's sign flipped"),
    _m("wo-row-cap-from-level", TD, "s_cap = max((c - u0) / a, 0.0)",
       "s_cap = max(c / a, 0.0)", WAVE_OFF_TESTS,
       "wave_off_path (one row): the time to the climb cap counted from level flight, not "
       "from the sink at the start"),
    _m("wo-row-cap-ignored", TD,
       "    climb = u0 * s1 + 0.5 * a * s1 * s1 + max(u0 + a * s_cap, c) * (s - s1)\n"
       "    u = np.where(s < s_cap, u0 + a * s, max(u0, c))\n",
       "    climb = u0 * s + 0.5 * a * s * s\n    u = u0 + a * s\n", WAVE_OFF_TESTS,
       "wave_off_path (one row): the max_climb cap ignored (the aircraft accelerates upward "
       "for ever)"),
    _m("wo-batch-start-velocity-sign", TD,
       "h0, u0 = interp_rows(d, height, t0), -interp_rows(d, sink, t0)",
       "h0, u0 = interp_rows(d, height, t0), interp_rows(d, sink, t0)", WAVE_OFF_TESTS,
       "wave_off_path (batch): the start's vertical velocity taken as +sink (climbing)"),
    _m("wo-row-start-height", TD,
       "h0 = height[i0] + w * (height[i0 + 1] - height[i0])", "h0 = height[i0]",
       WAVE_OFF_TESTS,
       "wave_off_path (one row): the start height not interpolated between samples"),
    _m("wo-row-climb-on-path", TD, "    h_out[i:] = h0 + climb\n",
       "    h_out[i:] = height[i:] + climb\n", WAVE_OFF_TESTS,
       "wave_off_path (one row): the climb added to the approach path instead of to the "
       "height at the manoeuvre's start"),
    # deck_env/flight.py ----------------------------------------------------------------------
    _m("fly-dispersion-rate-sign", FL, "return -w0 * d + deviation, w0 - deviation_rate",
       "return -w0 * d + deviation, w0 + deviation_rate", FLIGHT_TESTS,
       "fly_approach: the tracking error's rate with the wrong sign (climbing raises the sink "
       "rate)"),
    _m("fly-dispersion-height-dropped", FL, "return -w0 * d + deviation, w0 - deviation_rate",
       "return -w0 * d, w0 - deviation_rate", FLIGHT_TESTS,
       "fly_approach: the tracking error left out of the path's height (only its rate kept)"),
    _m("fly-wave-off-from-glideslope", FL,
       "h, s = wave_off_path(flight.d, float(d_call), flight.height, flight.sink, "
       "aircraft.manoeuvre)",
       "h, s = wave_off_path(flight.d, float(d_call), -aircraft.approach.sink_rate * flight.d, "
       "np.full(flight.d.size, aircraft.approach.sink_rate), aircraft.manoeuvre)", FLIGHT_TESTS,
       "wave_off: the manoeuvre flown from the nominal glideslope, not from the dispersed path"),
    _m("fly-wave-off-touch-ignored", FL, "    if bool(td.contact[0]):\n",
       "    if False:\n", FLIGHT_TESTS,
       "wave_off: a hook that met the deck during the manoeuvre reported as a clean wave-off"),
    _m("src-plain-params-dropped", SRC,
       '            "params": describe(params),\n',
       '            "params": describe({k: v for k, v in params.items()\n'
       '                                if not isinstance(v, (int, float))}),\n', CACHE_TESTS,
       "forecast source identity: plain numeric hyperparameters left out of the cache key (two "
       "orders of one predictor share a file)"),
    _m("sb3-untyped-serialized-unseen", "agents/sb3_zip.py",
       'isinstance(v, dict) and ":serialized:" in v}',
       'isinstance(v, dict) and ":serialized:" in v\n'
       '                  and ":type:" in v}', ("tests/agents/test_sb3_zip.py",),
       "safe SB3 loader: a serialized entry without a ':type:' marker not seen (a crafted zip "
       "would then run code in PPO.load)"),
    _m("rc-code-roots-without-physics", "deck_env/rotorcraft/tables.py",
       'code_roots: ClassVar[tuple[str, ...]] = ("deck_env.forecasts", '
       '"deck_env.rotorcraft.tables")',
       'code_roots: ClassVar[tuple[str, ...]] = ("deck_env.forecasts",)', CACHE_TESTS,
       "the rotorcraft tables' cache key: the code version without the rotorcraft's physics "
       "(an edited recovery model reuses stale tables)"),
    _m("records-identity-abspath", "deck_env/records.py",
       'return ("path", os.path.realpath(os.fspath(r)))',
       'return ("path", os.path.abspath(os.fspath(r)))', ("tests/deck_env/test_records.py",),
       "the splits' record identity without realpath (a symlinked file in train and test)"),
    _m("io-header-any-number", "deck_env/motion/_text_table.py",
       "    numeric = all(_is_number(f) for f in fields0)",
       "    numeric = any(_is_number(f) for f in fields0)",
       ("tests/deck_env/motion/test_io.py",),
       "text loader, header='auto': a header line with one numeric name taken for data"),
    # deck_env/rotorcraft/physics.py: the recovery's outcome -----------------------------------
    _m("rc-securing-window-ignored", RCP,
       "    secure_roll = np.maximum.reduce([np.abs(roll_td), roll_end,\n"
       "                                     np.where(window, ar, 0.0).max(axis=1)])\n",
       "    secure_roll = np.maximum.reduce([np.abs(roll_td), roll_end])\n", RC_OUTCOME_TESTS,
       "rotorcraft contact: the roll inside the securing window ignored (only at touchdown and "
       "at the window's end)"),
    _m("rc-precedence-attitude-first", RCP,
       "    codes[(np.abs(batch.roll) > limits.max_roll)\n"
       "          | (np.abs(batch.pitch) > limits.max_pitch)] = ATTITUDE_EXCEEDED\n"
       "    codes[batch.sink_rate > limits.max_sink_rate] = HARD_LANDING\n",
       "    codes[batch.sink_rate > limits.max_sink_rate] = HARD_LANDING\n"
       "    codes[(np.abs(batch.roll) > limits.max_roll)\n"
       "          | (np.abs(batch.pitch) > limits.max_pitch)] = ATTITUDE_EXCEEDED\n",
       RC_OUTCOME_TESTS,
       "rotorcraft classify: an attitude exceedance beats a hard landing (the precedence "
       "reversed)"),
    _m("obs-realised-clearance-early", "deck_env/observer.py",
       "obs[self._ramp_passed, self._i_clearance] = view.clearance",
       "obs[:, self._i_clearance] = view.clearance",
       ("tests/deck_env/test_env.py::"
        "test_the_realised_ramp_clearance_is_observed_only_once_the_ramp_is_passed",),
       "observer: the true future ramp clearance shown before the hook has passed the ramp "
       "(the truth leaks into the observation)"),
    _m("fly-dispersion-fixed-generator", FL,
       "e, rate = aircraft.dispersion.sample(rng, 1, d.shape[0], g.fs)",
       "e, rate = aircraft.dispersion.sample(np.random.default_rng(0), 1, d.shape[0], g.fs)",
       FLIGHT_TESTS,
       "fly_approach: every approach flies the same tracking error (a fixed generator, not the "
       "env's np_random)"),
    _m("fly-wave-off-strike-at-the-call", FL,
       "        return WaveOffResult(d_call, code, td, max(d_call, aircraft.ramp_time), True)",
       "        return WaveOffResult(d_call, code, td, d_call, True)", FLIGHT_TESTS,
       "wave_off: a ramp strike during the manoeuvre reported at the call, not when the hook "
       "reaches the ramp"),
    _m("fly-wave-off-contact-a-trap", FL,
       "code if code in UNSAFE_CODES else TOUCH_AND_GO", "code", FLIGHT_TESTS,
       "wave_off: a wave-off that meets the deck in the wires scored as a trap (the old rule)"),
    _m("fly-wave-off-margin-ignored", FL,
       "    if td.min_clearance[0] < aircraft.manoeuvre.margin_m:\n",
       "    if td.min_clearance[0] < 0.0:\n", FLIGHT_TESTS,
       "wave_off: a hook passing within the margin over the wires counted a clean wave-off"),
    # deck_env/approach.py (the tracking error: an AR(2) from its stationary start) ------------
    _m("disp-start-independent", AP,
       "x1 = rho1 * x0 + u[:, 1] * math.sqrt(var * (1.0 - rho1 * rho1))",
       "x1 = u[:, 1] * math.sqrt(var)", DISPERSION_TESTS,
       "dispersion: the second start sample drawn independently of the first (non-stationary "
       "start)"),
    _m("disp-start-zero-state", AP, "zi = np.array([a1 * x1 + a2 * x0, a2 * x1]).T",
       "zi = np.zeros((m, 2))", DISPERSION_TESTS,
       "dispersion: the recursion after the start restarted from rest (forgets x0, x1)"),
    _m("disp-variance", AP,
       "var = (1.0 - a2) / ((1.0 + a2) * ((1.0 - a2) ** 2 - a1 * a1))",
       "var = (1.0 + a2) / ((1.0 - a2) * ((1.0 - a2) ** 2 - a1 * a1))", DISPERSION_TESTS,
       "dispersion: the AR(2)'s stationary variance with 1 + a2 and 1 - a2 swapped (the start "
       "far calmer than the process)"),
    _m("disp-rate-unscaled", AP, "return x[:, 1:], (x[:, 1:] - x[:, :-1]) * fs",
       "return x[:, 1:], (x[:, 1:] - x[:, :-1])", DISPERSION_TESTS,
       "dispersion: the rate is the per-sample difference, not per second"),
    _m("disp-undamped-frequency", AP, "theta = w * math.sqrt(1.0 - z * z) * dt",
       "theta = w * dt", DISPERSION_TESTS,
       "dispersion: the poles at the undamped, not the damped, natural frequency"),
    # agents/benchmark/verdicts.py ----------------------------------------------------------------
    _m("verd-costs-point-cheaper", VD, "    if diff.high < 0:\n", "    if diff.value < 0:\n",
       VERDICT_TESTS, "compare_costs: 'cheaper' from the point estimate (the interval need not "
       "exclude 0)"),
    _m("verd-costs-point-costlier", VD, "    if diff.low > 0:\n", "    if diff.value > 0:\n",
       VERDICT_TESTS, "compare_costs: 'costlier' from the point estimate (the interval need not "
       "exclude 0)"),
    _m("verd-costs-touching-cheaper", VD, "    if diff.high < 0:\n", "    if diff.high <= 0:\n",
       VERDICT_TESTS, "compare_costs: an interval ending at 0 counted as excluding it (cheaper)"),
    _m("verd-costs-touching-costlier", VD, "    if diff.low > 0:\n", "    if diff.low >= 0:\n",
       VERDICT_TESTS, "compare_costs: an interval starting at 0 counted as excluding it "
       "(costlier)"),
    _m("verd-rates-point", VDL, "    if hi < 0:\n        return Verdict(\"lower\"",
       "    if pa < pb:\n        return Verdict(\"lower\"", LIB_VERDICT_TESTS,
       "compare_rates: 'lower' from the point rates (Newcombe's interval ignored)"),
    _m("verd-newcombe-low-terms", VDL,
       "low = d - math.sqrt((p1 - l1) ** 2 + (u2 - p2) ** 2)",
       "low = d - math.sqrt((p1 - l1) ** 2 + (p2 - l2) ** 2)", LIB_VERDICT_TESTS,
       "newcombe_interval: the lower end from the wrong Wilson half-widths"),
    _m("verd-newcombe-high-terms", VDL,
       "high = d + math.sqrt((u1 - p1) ** 2 + (p2 - l2) ** 2)",
       "high = d + math.sqrt((u1 - p1) ** 2 + (u2 - p2) ** 2)", LIB_VERDICT_TESTS,
       "newcombe_interval: the upper end from the wrong Wilson half-widths"),
    _m("verd-newcombe-z-ignored", VDL,
       "    l1, u1 = wilson_interval(k1, n1, z)\n    l2, u2 = wilson_interval(k2, n2, z)\n",
       "    l1, u1 = wilson_interval(k1, n1)\n    l2, u2 = wilson_interval(k2, n2)\n",
       LIB_VERDICT_TESTS, "newcombe_interval: the z argument ignored (always 95 %)"),
    _m("verd-tie-strict", VDL, "abs(value_a - value_b) <= rtol * scale",
       "abs(value_a - value_b) < rtol * scale", LIB_VERDICT_TESTS,
       "compare_deterministic: a difference exactly at the tolerance no longer a tie"),
    _m("verd-tie-absolute", VDL, "abs(value_a - value_b) <= rtol * scale",
       "abs(value_a - value_b) <= rtol", LIB_VERDICT_TESTS,
       "compare_deterministic: the tie tolerance absolute, not relative"),
    _m("verd-tie-smaller-scale", VDL, "scale = max(abs(value_a), abs(value_b))",
       "scale = min(abs(value_a), abs(value_b))", LIB_VERDICT_TESTS,
       "compare_deterministic: the tolerance relative to the smaller figure"),
    _m("verd-rank-touching", VD, "d.low <= 0 <= d.high", "d.low < 0 < d.high", VERDICT_TESTS,
       "rank_with_ties: an interval touching 0 not counted as a tie with the best"),
    _m("verd-window-first-point", VD, "first = diff_first.low > 0",
       "first = diff_first.value > 0", VERDICT_TESTS,
       "window_optimum: the shortest window's excess cost from the point estimate"),
    _m("verd-window-last-edge", VD, "if i in (0, len(costs) - 1):", "if i == 0:",
       VERDICT_TESTS, "window_optimum: a cheapest window at the long end called interior"),
    # predictor/conformal.py -------------------------------------------------------------------
    _m("conf-rank-no-correction", CF, "k = int(math.ceil((n + 1) * c - _FUZZ))",
       "k = int(math.ceil(n * c - _FUZZ))", CONFORMAL_TESTS,
       "rank: ceil(n c) instead of the split-conformal ceil((n + 1) c)"),
    _m("conf-rank-fuzz-sign", CF, "k = int(math.ceil((n + 1) * c - _FUZZ))",
       "k = int(math.ceil((n + 1) * c + _FUZZ))", CONFORMAL_TESTS,
       "rank: an exact integer (n + 1) c rounded up one rank"),
    _m("conf-rank-refuses-n", CF, "        if k > n:\n", "        if k >= n:\n",
       CONFORMAL_TESTS, "rank: a coverage needing the largest residual refused as infinite"),
    _m("conf-halfwidth-level", CF,
       "p = np.array([self.rank(coverage) / self.n_residuals])",
       "p = np.array([self.rank(coverage) / (self.n_residuals + 1)])", CONFORMAL_TESTS,
       "halfwidth: the table read at k / (n + 1) instead of k / n (one order statistic low)"),
    _m("conf-table-floor-rank", CFF, "ranks = np.maximum(1, -(-n * j // k))",
       "ranks = np.maximum(1, n * j // k)", CONFORMAL_TESTS,
       "quantile table: floor(n j / k) instead of ceil (compressed tables one order statistic "
       "low)"),
    _m("conf-calibration-floor", CFF, "z = r / np.maximum(rs.spreads, min_spread)[:, None]",
       "z = r / rs.spreads[:, None]", CONFORMAL_TESTS,
       "calibration: the spread floor not applied to the calibration windows"),
    _m("conf-prediction-floor", CF,
       "return max(float(spread), self.min_spread)", "return float(spread)", CONFORMAL_TESTS,
       "scale_for: the spread floor not applied at prediction (a calm window gets a zero "
       "interval)"),
    _m("conf-residual-sign", CFF, "        return self.truth - self.predictions\n",
       "        return self.predictions - self.truth\n", CONFORMAL_TESTS,
       "residuals: forecast - truth (the signed quantiles mirrored)"),
    _m("conf-cdf-unshrunk", CF, "res = (n * out + 0.5) / (n + 1)", "res = out",
       CONFORMAL_TESTS, "cdf: the empirical CDF not shrunk toward 1/2 (0 beyond every "
       "residual)"),
    _m("conf-median-rank", CF, "np.where(qs >= 0.5, up, down)", "np.where(qs > 0.5, up, down)",
       CONFORMAL_TESTS, "quantile_ranks: the median's rank rounded down"),
    # predictor/shrinkage.py -------------------------------------------------------------------
    _m("shr-clip-upper", SH, "for x in np.clip(raw, 0.0, 1.0))",
       "for x in np.maximum(raw, 0.0))", SHRINK_TESTS,
       "fit_shrinkage: weights not clipped at 1 (an over-confident blend amplifies the base)"),
    _m("shr-clip-lower", SH, "for x in np.clip(raw, 0.0, 1.0))",
       "for x in np.minimum(raw, 1.0))", SHRINK_TESTS,
       "fit_shrinkage: weights not clipped at 0 (a negative blend)"),
    _m("shr-truth-not-demeaned", SH,
       "num += np.sum(g * (r.truth - r.window_mean[:, None]), axis=0)",
       "num += np.sum(g * r.truth, axis=0)", SHRINK_TESTS,
       "fit_shrinkage: the truth not taken relative to the window mean"),
    _m("shr-blend-toward-zero", SH, "            return self.mean_ + w * g\n",
       "            return w * (g + self.mean_)\n", SHRINK_TESTS,
       "ShrunkPredictor: blended toward 0 instead of the window mean"),
    _m("shr-derivative-slope-term", SH, "return w1 * g + w * g1", "return w * g1",
       SHRINK_TESTS, "ShrunkPredictor: the weight's slope left out of the first derivative"),
    _m("shr-second-derivative-factor", SH, "return 2.0 * w1 * g1 + w *",
       "return w1 * g1 + w *", SHRINK_TESTS,
       "ShrunkPredictor: the second derivative's cross term not doubled"),
    _m("shr-online-truth-off-by-one", SH,
       "truth = new[np.where(ready, target - before - 1, 0)]",
       "truth = new[np.where(ready, target - before - 2, 0)]", SHRINK_TESTS,
       "online shrinkage: the truth one sample after the lead"),
    _m("shr-online-no-prior", SH, "w = np.divide(n * ls + n0 * self.prior, total,",
       "w = np.divide(n * ls + 0.0 * self.prior, total,", SHRINK_TESTS,
       "online shrinkage: the prior weights ignored once anything has matured"),
    _m("shr-online-no-forgetting", SH, "            self.n *= f\n",
       "            pass\n", SHRINK_TESTS,
       "online shrinkage: the evidence count not forgotten with the sums"),
    _m("shr-online-stale-weights", SH, "            self._w = self._learner.weights()\n",
       "            pass\n", SHRINK_TESTS,
       "online shrinkage: the forecast keeps the prior weights (learned ones unused)"),
    _m("shr-online-mean-now", SH,
       "self._add(ready, self.g, truth - self.mean[:, None])",
       "self._add(ready, self.g, truth - float(np.mean(new)))", SHRINK_TESTS,
       "online shrinkage: the truth taken relative to the new samples' mean, not the "
       "origin's window mean"),
    _m("shr-slope-left", SH, "i = np.searchsorted(lt, x, side=\"right\") - 1",
       "i = np.searchsorted(lt, x, side=\"left\") - 1", SHRINK_TESTS,
       "ShrunkPredictor: the weight's slope at a point from the segment to its left"),
    _m("shr-many-slope-term", SH, "out[j, i] = w1 * g + w * g_all[1, k]",
       "out[j, i] = w * g_all[1, k]", SHRINK_TESTS,
       "ShrunkPredictor.predict_many (the env's path): the weight's slope left out of the "
       "first derivative"),
    _m("shr-prior-decay-sign", SH, "return tuple(float(math.exp(-x / d)) for x in leads)",
       "return tuple(float(math.exp(-d / max(x, 1e-9))) for x in leads)", SHRINK_TESTS,
       "decaying_prior: the lead and the decay time swapped (a prior that grows with the lead)"),
    _m("shr-mean-stale", SH, "self.mean_ = float(np.mean(y))",
       "self.mean_ = getattr(self, \"mean_\", float(np.mean(y)))",
       SHRINK_TESTS, "ShrunkPredictor: update keeps the first window's mean"),
    # predictor/ar.py (long-memory AR: stabilisation and refits) -------------------------------
    _m("ar-radius-unit-circle", ARF, "z_new = z * (radius / abs(z))", "z_new = z / abs(z)",
       AR_TESTS, "stabilize (outside): roots moved onto the unit circle, not to stable_radius"),
    _m("ar-outside-threshold", ARF, "    bad = mags >= 1.0\n", "    bad = mags >= radius\n",
       AR_TESTS, "stabilize (outside): roots between stable_radius and 1 moved too"),
    _m("ar-scale-uniform", ARF, "return coef * rho ** np.arange(1, coef.size + 1), True",
       "return coef * rho, True", AR_TESTS,
       "stabilize (scale): every coefficient scaled by rho (not a_k rho^k: not a radial "
       "scaling of the roots)"),
    _m("ar-scale-threshold", ARF, "threshold = 1.0 if mode == \"outside\" else radius",
       "threshold = 1.0", AR_TESTS,
       "stabilize (scale): fits with the largest root between stable_radius and 1 skipped"),
    _m("ar-schur-radius", ARF,
       "phi = -np.asarray(coef, dtype=np.float64) / radius ** np.arange(1, p + 1)",
       "phi = -np.asarray(coef, dtype=np.float64) / radius", AR_TESTS,
       "schur_stable: the radius applied to every coefficient alike"),
    _m("ar-refit-interval", ARF,
       "return every is not None and self._since_refit >= float(every) * self.fs_",
       "return every is not None and self._since_refit > float(every) * self.fs_", AR_TESTS,
       "update: refit_every_s due one sample late"),
    _m("ar-guard-bound-linear", ARG, "scale[over] = (limit / run[over]) ** 2",
       "scale[over] = limit / run[over]", AR_TESTS,
       "bounded forecast: a diverging forecast held at the bound, not brought back to the level"),
    _m("ar-guard-step-at-start", ARG, "    start = int(np.argmax(score))",
       "    start = 0", AR_TESTS, "level shift: the step placed at the start of the test window"),
    _m("ar-shift-level-not-raised", ARF,
       "        self.mean_ += h\n        self._corrections.append",
       "        self._corrections.append", AR_TESTS,
       "level shift: detected but the level left where it was"),
    _m("ar-shift-refit-whole-window", ARF,
       "                self._refit(y[y.size - self._shift_age - 1 :])",
       "                self._refit(y)", AR_TESTS,
       "level shift: the refit on the whole window, the step inside it"),
    _m("ar-settle-never", ARF, "        if left <= 0.0:\n            return fc\n",
       "        if left <= 1.0:\n            return fc\n", AR_TESTS,
       "level shift: the forecast after it never damped toward the level"),
    _m("ar-settle-forever", ARF, "        if left <= 0.0:\n            return fc\n",
       "        left = max(left, 0.5)\n", AR_TESTS,
       "level shift: the damping never fades out (forecasts shrunk for as long as the shift "
       "is in the window)"),
    _m("ar-many-orders-swapped", ARF, "                out[:, i] = p._predict_orders(q, ds)",
       "                out[:, i] = p._predict_orders(q, ds[::-1])", AR_TESTS,
       "ARPredictor.predict_many (the env's request): the derivative orders in reverse"),
    _m("base-negative-leads", "predictor/base.py",
       "    if not 0.0 <= lo <= hi <= MAX_LEAD_S:", "    if not lo <= hi <= MAX_LEAD_S:",
       ("tests/predictor/test_base.py", *AR_TESTS),
       "check_lead_times: negative leads (the past) accepted as forecasts"),
    _m("ar-shift-one-sided", ARF, "        if not abs(h) > limit:", "        if not h > limit:",
       AR_TESTS, "level shift: downward steps never detected"),
    _m("ar-detrend-slope-not-in-derivative", ARF,
       "                out[j] = v + self.slope_ if d == 1 else v", "                out[j] = v",
       AR_TESTS, "detrend: the line's slope left out of the first derivative"),
    _m("ar-short-window-cap", ARF, "ORDER_CAP_DIVISOR = 8", "ORDER_CAP_DIVISOR = 3", AR_TESTS,
       "order rule: the short-window cap back at n_d/3 (over-fits a 50 s window)"),
    _m("ar-bound-off", ARF, "            fc = bound_deviation(fc, self.bound_)[0]\n", "",
       AR_TESTS, "bounded forecast: the bound never applied"),
    # deck_env/forecasts/tables.py: the live mode's one-row path ----------------------------------
    _m("tab-row-weights-swapped", "deck_env/forecasts/tables.py",
       "fc_td = (deck[:4, lo] * w_lo + deck[:4, hi] * w)",
       "fc_td = (deck[:4, lo] * w + deck[:4, hi] * w_lo)",
       ("tests/deck_env/forecasts/test_tables.py::"
        "test_one_row_derive_equals_the_batch_rows_bit_for_bit",),
       "live one-row tables: the interpolation weights of the touchdown forecast swapped"),
    _m("tab-row-plan-one-key", "deck_env/forecasts/tables.py",
       "    entry = _ROW_PLANS.get(id(spec))\n    if entry is None or entry[0] is not spec:\n"
       "        while len(_ROW_PLANS) >= _PLAN_SPECS:\n"
       "            del _ROW_PLANS[next(iter(_ROW_PLANS))]\n"
       "        entry = _ROW_PLANS[id(spec)] = (spec, {})\n",
       "    entry = _ROW_PLANS.get(0)\n    if entry is None:\n"
       "        while len(_ROW_PLANS) >= _PLAN_SPECS:\n"
       "            del _ROW_PLANS[next(iter(_ROW_PLANS))]\n"
       "        entry = _ROW_PLANS[0] = (spec, {})\n",
       ("tests/deck_env/forecasts/test_tables.py::"
        "test_one_row_derive_equals_the_batch_rows_bit_for_bit",),
       "live one-row tables: the plans cached under one key (another spec's plan reused)"),
    _m("tab-deck-add-sign", "deck_env/forecasts/tables.py", "        np.subtract(z, t, out=z)",
       "        np.add(z, t, out=z)",
       ("tests/deck_env/forecasts/test_tables.py::"
        "test_deck_from_channels_in_place_equals_the_whole_array_formulas",),
       "deck_from_channels: the pitch term's sign flipped in the in-place path"),
    _m("tab-live-restore-only-back", "deck_env/forecasts/tables.py", "        if best > here:",
       "        if best > here and here < 0:",
       ("tests/deck_env/forecasts/test_tables.py::"
        "test_live_seek_restores_the_latest_snapshot_at_or_before_the_target",),
       "live forecaster: snapshots restored only when going back (every update run again)"),
    _m("tab-live-seek-left", "deck_env/forecasts/tables.py",
       "bisect.bisect_right(self._snapshot_keys, target)",
       "bisect.bisect_left(self._snapshot_keys, target)",
       ("tests/deck_env/forecasts/test_tables.py::"
        "test_live_seek_restores_the_latest_snapshot_at_or_before_the_target",),
       "live forecaster: the snapshot at the target itself skipped"),
    _m("ar-gate-limit-unsquared", ARG,
       "return rr < limit * limit * den_min * (1.0 - GATE_MARGIN)",
       "return rr < limit * den_min * (1.0 - GATE_MARGIN)", AR_TESTS,
       "step-test gate: the bound compared with the limit, not its square (skips real steps)"),
    _m("ar-gate-off", ARF,
       "            if no_step_beyond(r, self._responses[1], min_len, limit):",
       "            if False:", AR_TESTS, "step-test gate: never skips (the cost, not the bits)"),
    _m("ar-block-memo-phase", ARF, "memo = self._block_memo.get(end % d)",
       "memo = self._block_memo.get(0)", AR_TESTS,
       "AR state: block means reused across a shifted block grid"),
    _m("ar-residual-memo-wrong-end", ARF,
       "r = new if q == k else np.concatenate([memo[1][q:], new])",
       "r = new if q == k else np.concatenate([memo[1][: k - q], new])", AR_TESTS,
       "step test: the reused residuals taken from the wrong end"),
    _m("ar-spline-c2-c3", ARF, "    c0, c1, c2, c3 = coef\n", "    c0, c1, c3, c2 = coef\n",
       AR_TESTS, "forecast spline: the quadratic and cubic coefficients swapped"),
    # predictor/_lib/intervals.py -----------------------------------------------------------------
    _m("boot-level-90", IV, "    alpha = (1 - level) / 2\n", "    alpha = 1 - level\n",
       INTERVAL_TESTS,
       "bootstrap: a 90 % interval reported as 95 %"),
    _m("boot-nan-kept", IV, "    values = values[np.isfinite(values)]\n", "", INTERVAL_TESTS,
       "bootstrap: NaN resamples kept (the interval becomes NaN)"),
    _m("boot-seed-ignored", IV, "np.random.default_rng(seed).integers",
       "np.random.default_rng(0).integers", INTERVAL_TESTS, "bootstrap: the seed ignored"),
    _m("boot-last-unit", IV, "integers(0, max(n, 1), size=(n_boot, n))",
       "integers(0, max(n - 1, 1), size=(n_boot, n))", INTERVAL_TESTS,
       "bootstrap: resamples never draw the last unit"),
    _m("wilson-centre", IV, "centre = (p + z2 / (2 * n)) / denom",
       "centre = (p + z2 / n) / denom", INTERVAL_TESTS, "Wilson: centre shifted twice as far"),
    _m("wilson-half", IV, "z2 / (4 * n * n)", "z2 / (2 * n * n)", INTERVAL_TESTS,
       "Wilson: half-width term wrong"),
    _m("wilson-denominator", IV, "denom = 1.0 + z2 / n", "denom = 1.0", INTERVAL_TESTS,
       "Wilson: the 1 + z^2/n denominator dropped"),
    # agents/stats.py ----------------------------------------------------------------------
    _m("stats-estimate-seed", ST,
       "low, high = bootstrap_interval(statistic, n, n_boot=n_boot, seed=seed)",
       "low, high = bootstrap_interval(statistic, n, n_boot=n_boot, seed=0)", STATS_TESTS,
       "estimate: the bootstrap seed not passed on"),
    _m("stats-estimate-value", ST, "value = float(statistic(np.arange(n))) if n > 0",
       "value = float(statistic(np.arange(n - 1))) if n > 0", STATS_TESTS,
       "estimate: the point value leaves out the last unit"),
    _m("stats-rate-centre", ST, "    value = k / n if n > 0 else math.nan",
       "    value = (low + high) / 2 if n > 0 else math.nan", STATS_TESTS,
       "rate: the interval's midpoint reported as the rate"),
    # agents/evaluation.py (summary) -------------------------------------------------------
    _m("eval-paired-sign", EV, "x.cost(costs) - y.cost(costs) for x, y in zip(a, b",
       "y.cost(costs) - x.cost(costs) for x, y in zip(a, b", EVALUATION_TESTS,
       "paired_cost_difference: b - a instead of a - b"),
    _m("eval-budget-truncated", EV,
       "return self.terminated and not self.recovered and not self.unsafe",
       "return (self.terminated or self.truncated) and not self.recovered and not self.unsafe",
       EVALUATION_TESTS, "budget_exhausted: truncated episodes counted"),
    _m("eval-budget-unsafe", EV,
       "return self.terminated and not self.recovered and not self.unsafe",
       "return self.terminated and not self.recovered", EVALUATION_TESTS,
       "budget_exhausted: episodes ended by an unsafe outcome counted"),
    _m("eval-per-recovery-mean", EV,
       "return float(counts[idx].sum() / r) if r > 0 else math.nan",
       "return float(counts[idx].mean()) if r > 0 else math.nan", EVALUATION_TESTS,
       "summary: wave-offs and bolters per episode instead of per recovery"),
    _m("eval-per-landing-denominator", EV,
       "per_landing=rate(n_unsafe_landings, n_landings)",
       "per_landing=rate(n_unsafe_landings, n_approaches)", EVALUATION_TESTS,
       "summary: unsafe per landing divided by approaches"),
    _m("eval-missed-denominator", EV, '"missed_opportunity_rate": rate(n_missed, n_approaches)',
       '"missed_opportunity_rate": rate(n_missed, n_wave_offs)', EVALUATION_TESTS,
       "summary: missed opportunities per wave-off instead of per approach"),
    _m("eval-missed-bolters", EV, 'return self.oracle_at_wave_offs.count("trap")',
       "return sum(o not in UNSAFE for o in self.oracle_at_wave_offs)", EVALUATION_TESTS,
       "missed opportunities: wave-offs of would-be bolters counted"),
    _m("eval-landings-safe-only", EV,
       "return sum(o in SAFE_LANDING or o in UNSAFE for o in self.outcomes)",
       "return sum(o in SAFE_LANDING for o in self.outcomes)", EVALUATION_TESTS,
       "landings: unsafe outcomes not counted as landings"),
    _m("eval-cost-bolter", EV, "costs.c_bolter * self.n_bolters",
       "costs.c_waveoff * self.n_bolters", EVALUATION_TESTS,
       "cost: bolters charged at the wave-off cost"),
    _m("eval-first-approach-last", EV, 'self.outcomes[0] == "wave_off"',
       'self.outcomes[-1] == "wave_off"', EVALUATION_TESTS,
       "first-approach wave-off rate reads the last approach"),
    _m("eval-expected-cost-sum", EV, "estimate(lambda idx: float(cost[idx].mean())",
       "estimate(lambda idx: float(cost[idx].sum())", EVALUATION_TESTS,
       "expected cost: the sum over episodes instead of the mean"),
    _m("eval-mean-time-nan", EV, "        t = t[np.isfinite(t)]\n", "", EVALUATION_TESTS,
       "summary: unrecovered episodes (NaN times) kept in the mean time to recovery"),
    _m("eval-max-approaches-late", EV, "and flown >= max_approaches", "and flown > max_approaches",
       ("tests/agents/test_evaluation.py::"
        "test_max_approaches_stops_an_episode_after_its_first_approaches",),
       "run_episode: a first-approach sample flies one approach too many"),
    _m("eval-stopped-costed", EV, "        if self.stopped_after is not None:\n",
       "        if False:\n", ("tests/agents/test_evaluation.py::"
                              "test_max_approaches_stops_an_episode_after_its_first_approaches",),
       "EpisodeRecord.cost: an episode stopped after its first approach gets an episode cost"),
    # the forecast cache key (deck_env/forecasts/cache.py, sources.py, grid.py, shrinkage.py) --
    _m("cache-key-no-params", SRC, "            \"params\": describe(params),\n", "",
       CACHE_TESTS, "cache key: the predictor's hyperparameters left out (same class, other "
       "parameters share tables)"),
    _m("cache-key-no-update-interval", GR,
       "            \"update_every\": int(self.update_every),\n", "", CACHE_TESTS,
       "cache key: the forecast update interval left out"),
    _m("cache-key-no-spec", CA, "            \"spec\": spec.key_dict(),\n", "", CACHE_TESTS,
       "cache key: the forecast settings left out"),
    _m("cache-key-no-shrinkage-weights", SRC,
       "out[\"shrinkage\"] = {\"leads_s\": list(self.shrinkage.leads_s), \"weights\": w}",
       "out[\"shrinkage\"] = {\"leads_s\": list(self.shrinkage.leads_s)}", CACHE_TESTS,
       "cache key: the shrinkage weights left out (tables of other weights reused)"),
    _m("cache-code-names-only", CA, "        h.update(f.read_bytes())\n", "", CACHE_TESTS,
       "code version: the source files' names hashed, not their contents"),
    _m("cache-code-top-level-imports", CA,
       "for node in ast.walk(ast.parse(path.read_text(encoding=\"utf-8\"), filename=str(path))):",
       "for node in ast.parse(path.read_text(encoding=\"utf-8\"), filename=str(path)).body:",
       CACHE_TESTS, "code version: lazy (function-level) imports not followed, so a source "
       "file they import is not hashed"),
    _m("cache-code-from-submodule", CA,
       "            out |= {f\"{mod}.{a.name}\" for a in node.names}  # \"from pkg import "
       "submodule\"\n", "", CACHE_TESTS,
       "code version: 'from package import module' not followed (that module not hashed)"),
    _m("cache-code-foreign-files", CA, "        extra = _foreign_files(source.predictor)\n",
       "        extra = []\n", CACHE_TESTS,
       "code version: a predictor from another package hashed by class name only, not its "
       "source files"),
    _m("shrink-key-no-train", DS,
       "\"train\": [r.fingerprint() for r in train], \"format\": 1}", "\"format\": 1}",
       CACHE_TESTS, "shrinkage weights' key: the train records left out (weights of other "
       "records reused)"),
    # predictor/sine_summation.py (real-time update path) ----------------------------------
    _m("sine-refit-inverted", SS,
       "if rel > self.refit_rmse_ratio * max(self._rel_rmse_full, 1e-12):",
       "if rel < self.refit_rmse_ratio * max(self._rel_rmse_full, 1e-12):", SINE_TESTS,
       "update: the refit_rmse_ratio trigger inverted"),
    _m("sine-refit-interval", SS,
       "self._since_refit >= self.refit_interval_s * fs",
       "self._since_refit > self.refit_interval_s * fs", SINE_TESTS,
       "update: refit_interval_s due one sample late"),
    _m("sine-large-update", SS, "if due or n_new >= y.size // 4:",
       "if due or n_new > y.size // 4:", SINE_TESTS,
       "update: a quarter-window update warm-started"),
    _m("sine-since-not-reset", SS,
       "        self.n_full_fits_ += 1\n        self._since_refit = 0\n",
       "        self.n_full_fits_ += 1\n", SINE_TESTS,
       "full fit: the new-sample counter not reset"),
    _m("sine-flat-warm", SS, "if self.fallback_ is not None or self.n_sines_ == 0:",
       "if self.fallback_ is not None:", SINE_TESTS,
       "update: a window fitted with no sines is warm-started instead of refitted"),
    _m("sine-warm-count", SS,
       "        self.n_warm_updates_ += 1\n        rel = self._relative_rmse",
       "        rel = self._relative_rmse", SINE_TESTS,
       "update: fast-mode warm updates not counted"),
    _m("sine-since-not-counted", SS, "        self._since_refit += n_new\n", "", SINE_TESTS,
       "update: new samples not counted towards refit_interval_s"),
    _m("sine-basis-any-settings", SS,
       "basis[1] if basis is not None and basis[0] == settings else None",
       "basis[1] if basis is not None else None", SINE_TESTS,
       "update: the carried basis reused after the settings changed"),
    _m("sine-paper-shift", SS, "y, fs, self._params, n_new / fs, self._stride",
       "y, fs, self._params, n_new * fs, self._stride", SINE_TESTS,
       "paper update: the window shift passed in samples x rate instead of seconds"),
    _m("sine-predict-origin", SS, "t = (self.n_samples_ - 1) / self.fs_ + lead_times_s",
       "t = self.n_samples_ / self.fs_ + lead_times_s", SINE_TESTS,
       "predict: lead times counted from one sample after the window's end"),
    # predictor/_fast_fit.py ---------------------------------------------------------------
    _m("ff-recency-reversed", FF, "rate = 1.0 / (2.0 * recency_s)",
       "rate = -1.0 / (2.0 * recency_s)", SINE_TESTS,
       "recency weights reversed (the window's start weighted most)"),
    _m("ff-recency-squared", FF, "rate = 1.0 / (2.0 * recency_s)", "rate = 1.0 / recency_s",
       SINE_TESTS, "recency weights exp(2 (t - t_end) / recency_s) (time constant halved)"),
    _m("ff-phase-origin", FF, "phase = (phase_c - w * self.t_c + np.pi)",
       "phase = (phase_c + w * self.t_c + np.pi)", SINE_TESTS,
       "finish: phases moved to the wrong time origin"),
    _m("ff-block-gain", FF, "return np.sin(block * x) / (block * np.sin(x))",
       "return np.sin(block * x) / np.sin(x)", SINE_TESTS,
       "block gain not normalised by the block length"),
    _m("ff-jacobian-sign", FF,
       "d = data.tau * (phi[2::2] * c[1::2, None] - phi[1::2] * c[2::2, None])",
       "d = data.tau * (phi[2::2] * c[1::2, None] + phi[1::2] * c[2::2, None])", SINE_TESTS,
       "joint Levenberg-Marquardt: wrong Jacobian"),
    _m("ff-merge-drops-weaker", FF,
       "return int(np.argmax(amp / block_gain(w, self.block, self.fs)))",
       "return int(np.argmin(amp / block_gain(w, self.block, self.fs)))", SINE_TESTS,
       "warm-start repair: the weaker sine of a cancelling pair dropped"),
    _m("ff-block-gains-loop", FF, "out.append(math.sin(block * x) / (block * math.sin(x)))",
       "out.append(math.sin(block * x) / math.sin(x))", SINE_TESTS,
       "block gains (the plain-Python twin used to undo them) not normalised"),
    _m("ff-offset-unscaled", FF, "offset=self.mu + self.sd * offset,",
       "offset=self.mu + offset,", SINE_TESTS, "finish: the offset not scaled back"),
    _m("ff-rmse-unscaled", FF, "rmse = self.sd * self.full_rms_residual(w, ab, offset, phi)",
       "rmse = self.full_rms_residual(w, ab, offset, phi)", SINE_TESTS,
       "finish: fit_rmse_ left in normalised units"),
    _m("ff-lm-damping-inverted", FF, "                lam *= 10.0\n",
       "                lam *= 0.1\n", SINE_TESTS,
       "joint Levenberg-Marquardt: damping decreased after a rejected trial",
       note="treated as equivalent (not proven): it only acts after a rejected trial; from "
            "starts within about 0.7 Rayleigh "
            "resolutions of the truth no trial was rejected (identical results), and from "
            "further away neither version converged, so a test would pin a non-converging path"),
    _m("ff-no-exclusion-accepted", FF,
       "        ws.exclude(allowed, float(w[-1]), keep_out)\n", "", SINE_TESTS,
       "greedy: an accepted sine's neighbourhood left open to the next pick",
       note="treated as equivalent (not proven): identical fits (frequencies, rejections, "
            "fit RMSE) on clean and noisy 3-sine "
            "signals with n_sines=10: after an exact least-squares fit the residual has no "
            "local spectral maximum near an accepted sine, so the exclusion rarely acts"),
    _m("ff-peak-interpolation-sign", FF, "delta = 0.5 * (lm0 - lm2) / den",
       "delta = 0.5 * (lm2 - lm0) / den", SINE_TESTS,
       "candidate: parabolic peak interpolation in the wrong direction"),
    _m("ff-amp0-unweighted", FF,
       "        amp0 /= data.sw_mean  # the FFT of the weighted residual sees A times the mean "
       "weight\n", "", SINE_TESTS,
       "greedy: the candidate's amplitude not corrected for the recency weights"),
    # agents/baselines.py --------------------------------------------------------------------
    _m("agent-pitch-denominator", BL, "denom = self.tan_gs - sin_p", "denom = self.tan_gs + sin_p",
       AGENT_TESTS, "current-state agent: pitch term of the touchdown point sign-flipped"),
    _m("agent-pitch-clearance", BL,
       "clearance = -self.ramp_dx * self.tan_gs - z + self.ramp_dx * sin_p",
       "clearance = -self.ramp_dx * self.tan_gs - z - self.ramp_dx * sin_p", AGENT_TESTS,
       "current-state agent: pitch term of the ramp clearance sign-flipped"),
    _m("agent-rmse-clearance", BL, "min_ramp_clearance=th.min_ramp_clearance + extra,",
       "min_ramp_clearance=th.min_ramp_clearance,", AGENT_TESTS,
       "threshold agent: rmse_gain no longer raises the ramp-clearance minimum"),
    # the resolving benchmark (issue 22): common random numbers, no truncation, the statistics
    _m("crn-next-approach-from-the-call", "deck_env/env.py",
       "k_next, _ = next_approach_start(ep.k_start, groove, pattern, g.first_start, g.last_start)",
       "k_next, _ = next_approach_start(ep.k_start + ep.j, 0, pattern, g.first_start, "
       "g.last_start)", ("tests/deck_env/test_env.py",),
       "env: the next approach scheduled from the step the previous one ended at (agents that "
       "wave off at different times meet different deck windows)"),
    _m("crn-approach-stream-reused", "deck_env/env.py",
       "rng = approach_rng(ep.stream, ep.number + 1)", "rng = approach_rng(ep.stream, ep.number)",
       ("tests/deck_env/test_env.py",),
       "env: approach n + 1 draws from approach n's generator (every approach of an episode "
       "repeats the first one's tracking error and pattern)"),
    _m("wrap-off-by-one", "deck_env/env.py",
       "span = int(last_start) - int(first_start) + 1",
       "span = int(last_start) - int(first_start)", ("tests/deck_env/test_env.py",),
       "env: the cyclic approach start skips the record's last start"),
    _m("mdd-one-sided", "agents/comparison.py", "float(_st.norm.ppf(1 - alpha / 2))",
       "float(_st.norm.ppf(1 - alpha))", ("tests/agents/test_comparison.py",),
       "comparison: the minimum detectable difference (or the stratified interval) taken "
       "one-sided"),
    _m("strata-weights-ignored", "agents/comparison.py", "mean += w * float(xs.mean())",
       "mean += float(xs.mean()) / len(weights)", ("tests/agents/test_comparison.py",
                                                    "tests/agents/benchmark/test_resolution.py"),
       "post-stratification: the strata averaged with equal weights instead of their "
       "population shares"),
    _m("cluster-bootstrap-units", "agents/comparison.py",
       "    drawn = bootstrap_indices(n_clusters, n_boot, seed)  # (n_boot, C)",
       "    drawn = bootstrap_indices(n_clusters, n_boot, seed)[:, :1]  # (n_boot, C)",
       ("tests/agents/test_comparison.py",),
       "cluster bootstrap: each replicate draws one cluster instead of as many as there are"),
    _m("confirm-replaces-on-a-tie", "agents/benchmark/sweep.py",
       "return self.difference is not None and self.difference.high < 0",
       "return self.difference is not None and self.difference.value < 0",
       ("tests/agents/benchmark/test_decisions.py",),
       "selection: a sweep's pick replaces the default when merely cheaper on validation, not "
       "significantly cheaper"),
    _m("gap-anchored-wrong", "agents/benchmark/resolution.py",
       "r = ratio_of_sums(c0 - cc, c0 - ct, cl, n_boot=n_boot, seed=seed)",
       "r = ratio_of_sums(c0 - cc, c0, cl, n_boot=n_boot, seed=seed)",
       ("tests/agents/benchmark/test_resolution.py",),
       "value of the predictor: the gap taken to zero cost instead of to the true-future "
       "threshold"),
    # bring your own: identity, plug-ins, model configs, JSON cache files, seeds (issues 23, 25)
    _m("identity-no-private-attributes", SRC,
       "if k.startswith(\"_\") or not k.endswith(\"_\")})",
       "if not k.startswith(\"_\") and not k.endswith(\"_\")})",
       ("tests/deck_env/forecasts/test_cache.py::"
        "test_two_instances_differing_in_a_private_attribute_get_their_own_tables",),
       "cache identity: a user class's private attributes left out (two instances share "
       "tables)"),
    _m("plugin-not-checked", SRC, "    return check_predictor(obj, f\"predictor {name!r}\")",
       "    return obj", ("tests/agents/test_cli.py::"
                         "test_a_module_class_predictor_runs_through_evaluate",),
       "plug-in predictor: the contract not checked (a module attribute that is no predictor "
       "runs)"),
    _m("config-files-allowed", "agents/sb3_zip.py",
       "        if key in FILE_SETTINGS:\n",
       "        if False:\n", ("tests/agents/test_sb3_zip.py::"
                             "test_a_model_config_naming_files_or_code_is_refused",),
       "model config: records and cache_dir accepted (a model file makes the env read files)"),
    _m("config-plugin-allowed", "agents/sb3_zip.py",
       "        if key == \"predictor\" and not is_builtin_predictor(value):",
       "        if key == \"predictor\" and False:", ("tests/agents/test_sb3_zip.py::"
                                                   "test_a_model_config_naming_files_or_code_is_"
                                                   "refused",),
       "model config: a plug-in predictor accepted (a model file imports a module)"),
    _m("json-checksum-ignored", CA,
       "            if data.get(\"checksum\") != _json_checksum(value):",
       "            if False:", ("tests/deck_env/forecasts/test_cache.py::"
                                "test_an_edited_json_cache_file_is_rebuilt_not_used",),
       "cache: an edited shrinkage or calibration JSON file used"),
    _m("seeds-ignore-split", EV, "        seeds = split_seeds(split)",
       "        seeds = TEST_SEEDS", ("tests/agents/test_evaluation.py::"
                                     "test_default_seeds_follow_the_split",),
       "evaluate: validation episodes drawn from the test seeds"),
    _m("sweep-duplicates-kept", "agents/benchmark/sweep.py",
       "        if twice:  # each point once: a repeat would only duplicate results",
       "        if False:", ("tests/agents/test_evaluation.py::test_bad_input",),
       "sweep: a predictor or value given twice duplicates points and episodes"),
    _m("benchmark-settings-unchecked", "agents/benchmark/decisions.py",
       "                threshold_agent(p, env_id, **with_window({\"margin\": m}, w))",
       "                pass", ("tests/agents/benchmark/test_decisions.py::"
                               "test_a_bad_setting_is_refused_before_any_forecast_is_computed",),
       "benchmark: a bad margin refused only after the forecast tables"),
    _m("reset-record-float", "deck_env/replay.py",
       "        elif (isinstance(r, (bool, np.bool_)) or not isinstance(r, (int, np.integer))",
       "        elif (False", ("tests/deck_env/test_env.py::test_reset_options_are_checked",),
       "reset: options['record']=0.7 or True taken as a record index"),
    # -- deck_env: the env's step and observer, records and splits, rotorcraft, loaders, cache key
    # (issue 26; helper A adds here) ----------------------------------------------------------
    _m("de-env-cutoff-at-the-limit", DE_ENV, "(cutoff is None or ttg >= cutoff - _EPS)",
       "(cutoff is None or ttg > cutoff + _EPS)", DE_CUTOFF_TESTS,
       "env: a wave-off called exactly at wave_off_cutoff_s ignored (the limit exclusive)"),
    _m("de-env-mask-during-wave-off", DE_ENV,
       "        if ep is None or ep.wave_off is not None:\n            return False\n"
       "        ttg = self._ttg[ep.j]\n",
       "        if ep is None:\n            return False\n        ttg = self._ttg[ep.j]\n",
       DE_MASK_TESTS,
       "env: action_masks offers a second wave-off while one is in progress"),
    _m("de-env-budget-off-by-one", DE_ENV, "if ep.used >= self.config.approach_budget:",
       "if ep.used > self.config.approach_budget:", DE_BUDGET_TESTS,
       "env: one approach more than approach_budget flown"),
    _m("de-env-budget-penalty-replaces", DE_ENV, "reward += rw.budget_exhausted",
       "reward = rw.budget_exhausted", DE_BUDGET_TESTS,
       "env: the budget penalty replaces the last approach's reward instead of adding to it"),
    _m("de-env-unsafe-uncosted", DE_ENV, "reward, terminated, cost = rw.unsafe, True, 1.0",
       "reward, terminated, cost = rw.unsafe, True, 0.0", DE_OUTCOME_TESTS,
       "env: an unsafe outcome reported with info['cost'] 0"),
    _m("de-env-truncated-at-the-end", DE_ENV,
       "return obs, float(reward), bool(terminated), False, info",
       "return obs, float(reward), bool(terminated), bool(terminated), info", DE_BUDGET_TESTS,
       "env: the end of an episode reported as truncated as well as terminated"),
    _m("de-env-touchdown-a-step-late", DE_ENV,
       "        ep.j += 1\n        d_now = -self._ttg[ep.j] + _EPS\n",
       "        d_now = -self._ttg[ep.j] + _EPS\n        ep.j += 1\n", DE_TRAP_TESTS,
       "env: the touchdown checked against the previous step's time (reported a step late)"),
    _m("de-env-wave-off-resolved-at-the-call", DE_ENV,
       "return ep.wave_off.code if ep.wave_off.d_resolved <= d_now else -1",
       "return ep.wave_off.code", DE_LATE_WAVE_OFF_TESTS,
       "env: a wave-off that meets the ramp or deck reported at the step after the call, not "
       "when it is resolved"),
    _m("de-env-touch-and-go-rewarded-as-wave-off", DE_ENV,
       "reward = rw.wave_off if code == WAVE_OFF else rw.bolter",
       "reward = rw.bolter if code == BOLTER else rw.wave_off", DE_WAVE_OFF_HAND_TESTS,
       "env: a touch-and-go rewarded as a clean wave-off"),
    _m("de-env-wave-off-touchdown-of-the-approach", DE_ENV,
       "td = ep.flight.touchdown if ep.wave_off is None else ep.wave_off.touchdown",
       "td = ep.flight.touchdown", DE_WAVE_OFF_HAND_TESTS,
       "env: info['touchdown'] of a wave-off that met the deck is the approach's touchdown"),
    _m("de-env-touched-any-wave-off", DE_ENV,
       "touched = ep.wave_off is not None and ep.wave_off.touched",
       "touched = ep.wave_off is not None", DE_WAVE_OFF_HAND_TESTS,
       "env: wave_off_touched_deck set for a touch-and-go that never met the deck"),
    _m("de-info-elapsed-without-steps", DE_ENV, "elapsed = (ep.k_elapsed + ep.j) *",
       "elapsed = ep.k_elapsed *", DE_FLYING_TESTS,
       "env: info['elapsed_s'] leaves out the steps of the current approach"),
    _m("de-info-approach-the-next", DE_ENV,
       '"approach": int(ep.number if approach is None else approach),',
       '"approach": int(ep.number),', DE_PATTERN_TESTS,
       "env: info['approach'] of an ending approach names the next one"),
    _m("de-info-in-progress-after-the-end", DE_ENV,
       '"wave_off_in_progress": ep.wave_off is not None and outcome is None,',
       '"wave_off_in_progress": ep.wave_off is not None,', DE_IN_PROGRESS_TESTS,
       "env: a wave-off that ended the episode still reported in progress"),
    _m("de-env-pattern-fresh-generator", DE_ENV,
       "p = float(rng.uniform(lo, hi)) if hi > lo else lo",
       "p = float(np.random.default_rng().uniform(lo, hi)) if hi > lo else lo", DE_CRN_TESTS,
       "env: the pattern time drawn from a fresh unseeded generator (not reproducible)"),
    _m("de-env-elapsed-without-groove", DE_ENV, "ep.k_elapsed += groove + pattern",
       "ep.k_elapsed += pattern", DE_PATTERN_TESTS,
       "env: the elapsed time after an approach counts the pattern, not the groove"),
    _m("de-reset-stream-fresh-generator", DE_ENV,
       "stream = int(self.np_random.integers(2**63))",
       "stream = int(np.random.default_rng().integers(2**63))", DE_CRN_TESTS,
       "reset: the episode's stream drawn from a fresh generator, not the env's np_random"),
    _m("de-next-start-at-the-last-start", DE_ENV, "    if k <= last_start:\n",
       "    if k < last_start:\n", DE_WRAP_TESTS,
       "env: an approach due exactly at the record's last start wraps to the first"),
    _m("de-action-bool-accepted", DE_ENV,
       "if isinstance(a, bool) or not isinstance(a, int) or a not in (0, 1):",
       "if not isinstance(a, int) or a not in (0, 1):", DE_ACTION_TESTS,
       "env: True accepted as the action 1"),
    # deck_env/replay.py, scenario.py: the episode's record and start ---------------------------
    _m("de-replay-start-excludes-last", "deck_env/replay.py",
       "return scenario, int(self.np_random.integers(g.first_start, g.last_start + 1))",
       "return scenario, int(self.np_random.integers(g.first_start, g.last_start))",
       DE_EDGE_TESTS, "reset: the record's last approach start never drawn"),
    _m("de-replay-record-past-the-end", "deck_env/replay.py",
       "or not 0 <= int(r) < len(self.records)):", "or not 0 <= int(r) <= len(self.records)):",
       DE_RESET_TESTS, "reset: options['record'] one past the last record accepted"),
    _m("de-replay-record-fresh-generator", "deck_env/replay.py",
       "r = int(self.np_random.integers(len(self.records)))",
       "r = int(np.random.default_rng().integers(len(self.records)))", DE_DETERMINISM_TESTS,
       "reset: the record drawn from a fresh generator, not the env's np_random"),
    _m("de-start-at-last-excluded", "deck_env/scenario.py",
       "if not g.first_start <= k <= g.last_start:", "if not g.first_start <= k < g.last_start:",
       DE_RESET_TESTS, "reset: options['start_time'] at the record's last start refused"),
    # deck_env/observer.py, observation.py, grid.py: what the agent sees ----------------------
    _m("de-obs-clearance-unscaled", DE_OBSERVER,
       "clearance=self.layout.scale_clip(np.array([clr]), self._clearance)[0],",
       "clearance=np.float32(clr),", DE_CLEARANCE_TESTS,
       "observer: the realised ramp clearance patched in unscaled"),
    _m("de-obs-deviation-time-reversed", DE_OBSERVER,
       "d = -np.asarray(self.ttg, dtype=np.float64)",
       "d = np.asarray(self.ttg, dtype=np.float64)", DE_DEVIATION_TESTS,
       "observer: the glidepath deviation read at +time-to-go (the wrong side of touchdown)"),
    _m("de-obs-next-row", DE_OBSERVER,
       "        i0 = k_start - scenario.grid.k_first\n",
       "        i0 = k_start + 1 - scenario.grid.k_first\n", DE_DECK_NOW_TESTS,
       "observer: the table row of the next decision step observed (the future leaks)"),
    _m("de-obs-approaches-used-zero", DE_OBSERVER,
       "parts = (self._heads[:, used], t.current[rows]",
       "parts = (self._heads[:, 0], t.current[rows]",
       DE_PATTERN_TESTS, "observer: approaches_used always observed as 0"),
    _m("de-obs-row-shared", DE_OBSERVER, "return self._rows[j].copy()", "return self._rows[j]",
       ("tests/deck_env/test_observer.py::"
        "test_each_observation_is_a_new_array_the_caller_may_keep_or_write",),
       "observer: the approach's precomputed row handed out (a kept observation changes)"),
    _m("de-live-clearance-early", DE_OBSERVER,
       "    def _finish(self, obs: np.ndarray, j: int, view: ApproachView) -> np.ndarray:\n"
       "        if self._ramp_passed[j]:\n",
       "    def _finish(self, obs: np.ndarray, j: int, view: ApproachView) -> np.ndarray:\n"
       "        if True:\n", DE_LIVE_TESTS,
       "live observer: the true future ramp clearance shown before the ramp is passed"),
    _m("de-seed-words-shift", "deck_env/env.py", "            v >>= 32", "            v >>= 31",
       ("tests/deck_env/test_env.py::test_approach_rng_is_default_rng_of_the_stream_and_number",),
       "approach_rng: the seed words split wrongly (another stream than default_rng's)"),
    _m("de-live-forecasts-the-truth", DE_OBSERVER,
       "self.forecaster = LiveForecaster(scenario.measured, self.source, self.spec,",
       "self.forecaster = LiveForecaster(scenario.record, self.source, self.spec,",
       DE_LIVE_TESTS, "live observer: the predictor fed the true record, not the sensor's"),
    _m("de-obs-layout-unclipped", "deck_env/observation.py",
       "return (np.minimum(np.maximum(physical, low), high) / scales).astype(np.float32)",
       "return (physical / scales).astype(np.float32)", DE_DEVIATION_TESTS,
       "observation: values scaled without the clip to the field's physical range"),
    _m("de-layout-ttg-floor-zero", "deck_env/observation.py",
       'F("time_to_go", 1, 10.0, -late_s - 1.0, groove_time_s, "s",',
       'F("time_to_go", 1, 10.0, 0.0, groove_time_s, "s",', DE_DEVIATION_TESTS,
       "observation layout: time_to_go clipped at 0 (the steps after the nominal touchdown "
       "all look alike)"),
    _m("de-layout-used-below-budget", "deck_env/observation.py",
       'F("approaches_used", 1, 1.0, 0.0, float(approach_budget), "count",',
       'F("approaches_used", 1, 1.0, 0.0, float(approach_budget - 1), "count",',
       DE_DEVIATION_TESTS, "observation layout: approaches_used clipped one below the budget"),
    _m("de-ramp-passed-inverted", GR,
       "return (self.geometry.ramp_dx / self.approach.closure_speed - d0) < 0.0",
       "return (self.geometry.ramp_dx / self.approach.closure_speed - d0) > 0.0",
       DE_CLEARANCE_TESTS,
       "grid: ramp_passed inverted (the realised clearance observed before the ramp)"),
    _m("de-grid-steps-short", GR,
       "return int(math.ceil((self.groove_time_s + self.late_s) / self.decision_dt - 1e-9)) + 1",
       "return int(math.ceil((self.groove_time_s + self.late_s) / self.decision_dt - 1e-9))",
       DE_WAVE_OFF_HAND_TESTS,
       "grid: the decision steps stop one short of the end of the touchdown search"),
    _m("de-key-no-wave-off", GR, '            "wave_off": to_jsonable(self.manoeuvre),\n', "",
       DE_KEY_TESTS, "cache key: the wave-off manoeuvre left out of the spec's key"),
    _m("de-key-no-late", GR, '            "late_s": self.late_s,\n', "", DE_KEY_TESTS,
       "cache key: the touchdown search length left out of the spec's key"),
    _m("de-key-no-target", GR, '            "target": [g.target_x, g.target_y, g.ramp_x],\n', "",
       DE_KEY_TESTS, "cache key: the landing geometry left out of the spec's key"),
    _m("de-key-no-history", GR, '            "history_s": self.history,\n', "", DE_KEY_TESTS,
       "cache key: the env's history left out of the spec's key"),
    _m("de-key-no-grid", CA,
       '            "grid": [grid.t0, grid.dt, grid.k_first, grid.n_k, grid.n_history,\n'
       "                     grid.first_start, grid.last_start],\n", "", DE_KEY_TESTS,
       "cache key: the decision grid left out of a record's table key"),
    _m("de-key-no-record", CA, '            "record": record.fingerprint(),\n', "",
       DE_KEY_TESTS, "cache key: the record left out (two records share tables)"),
    _m("de-src-class-dropped", SRC,
       '            "class": f"{cls.__module__}.{cls.__qualname__}",\n'
       '            "params": describe(params),\n',
       '            "params": describe(params),\n', DE_SOURCE_TESTS,
       "forecast source identity: the predictor's class left out (two user classes with the "
       "same parameters share tables)"),
    # deck_env/records.py: splits, synthesis cache ---------------------------------------------
    _m("de-splits-overlap", DE_RECORDS, '"test": (3, 4, 7, 8, 9, 10),',
       '"test": (3, 4, 6, 8, 9, 10),', DE_SPLIT_TESTS,
       "splits: a validation realization also in the test split"),
    _m("de-split-realizations-train", DE_RECORDS,
       "conditions=conds, realizations=SPLITS[split], duration=duration_s",
       "conditions=conds, realizations=SPLITS[\"train\"], duration=duration_s", DE_SPLIT_TESTS,
       "records_for_split: every split synthesised from the train realizations"),
    _m("de-record-store-without-realization", DE_RECORDS,
       '        what = {"condition": condition, "realization": int(realization), **what_settings}\n'
       '        path, key = cache.path(f"{condition}-{realization}-record", what, None,\n',
       '        what = {"condition": condition, **what_settings}\n'
       '        path, key = cache.path(f"{condition}-record", what, None,\n', DE_STORE_TESTS,
       "record cache: the realization in neither the key nor the file name (every realization "
       "one file; either alone is equivalent: the other still tells the files apart)"),
    _m("de-record-store-without-sea", DE_RECORDS,
       '{"duration_s": float(duration_s), "hull": hull, "sea": sea}',
       '{"duration_s": float(duration_s), "hull": hull}', DE_STORE_TESTS,
       "record cache: the sea model left out of the key (a long-crested record served for a "
       "short-crested set)"),
    # deck_env/rotorcraft/physics.py ------------------------------------------------------------
    _m("de-rc-hard-at-the-limit", RCP,
       "    codes[batch.sink_rate > limits.max_sink_rate] = HARD_LANDING\n",
       "    codes[batch.sink_rate >= limits.max_sink_rate] = HARD_LANDING\n", DE_RC_PHYSICS,
       "rotorcraft classify: a sink rate exactly at the limit a hard landing"),
    _m("de-rc-attitude-pitch-dropped", RCP,
       "    codes[(np.abs(batch.roll) > limits.max_roll)\n"
       "          | (np.abs(batch.pitch) > limits.max_pitch)] = ATTITUDE_EXCEEDED\n",
       "    codes[np.abs(batch.roll) > limits.max_roll] = ATTITUDE_EXCEEDED\n", DE_RC_PHYSICS,
       "rotorcraft classify: the pitch limit at contact ignored"),
    _m("de-rc-secure-pitch-window-ignored", RCP,
       "    secure_pitch = np.maximum.reduce([np.abs(pitch_td), pitch_end,\n"
       "                                      np.where(window, ap, 0.0).max(axis=1)])\n",
       "    secure_pitch = np.maximum.reduce([np.abs(pitch_td), pitch_end])\n", DE_RC_PHYSICS,
       "rotorcraft contact: the pitch inside the securing window ignored"),
    _m("de-rc-secured-resolved-at-contact", RCP,
       "out = np.where(codes == SECURED, batch.d + securing_s, out)",
       "out = np.where(codes == SECURED, batch.d, out)", DE_RC_PHYSICS,
       "rotorcraft: a secured landing resolved at contact, before the securing window ends"),
    _m("de-rc-not-secured-at-contact", RCP,
       "out = np.where(codes == NOT_SECURED, batch.d_break, batch.d)",
       "out = np.where(codes == NOT_SECURED, batch.d, batch.d)", RC_OUTCOME_TESTS,
       "rotorcraft: not secured resolved at contact, not when the attitude breaks the limit"),
    # deck_env/rotorcraft/env.py: the recovery episode -------------------------------------------
    _m("de-rc-env-per-second-dropped", DE_RC_ENV, "reward = self.rewards.per_second * self._dt",
       "reward = 0.0", (f"{_DE_RC}test_reward_per_second_charges_every_step",),
       "rotorcraft env: the cost of time not charged"),
    _m("de-rc-env-timeout-a-step-late", DE_RC_ENV,
       "                ep.hover_from = t1\n                if t1 >= budget_end - _EPS:\n",
       "                ep.hover_from = t1\n                if t1 > budget_end + _EPS:\n",
       (f"{_DE_RC}test_holding_spends_the_budget",),
       "rotorcraft env: the hover budget's end exclusive (a timeout a step late)"),
    _m("de-rc-env-abort-after-budget-no-timeout", DE_RC_ENV,
       'return "aborted", {}, True, rw.abort + rw.timeout',
       'return "aborted", {}, True, rw.abort',
       (f"{_DE_RC}test_an_abort_back_at_the_hover_after_the_budget_ends_the_episode_with_a_"
        "timeout",),
       "rotorcraft env: an abort back after the budget not charged the timeout"),
    _m("de-rc-env-unsafe-rewarded", DE_RC_ENV,
       "reward = rw.secured if td.code == SECURED else rw.unsafe", "reward = rw.secured",
       RC_OUTCOME_TESTS, "rotorcraft env: an unsafe landing rewarded as secured"),
    _m("de-rc-env-unsafe-uncosted", DE_RC_ENV,
       "cost = 1.0 if outcome is not None and outcome in _UNSAFE else 0.0", "cost = 0.0",
       RC_OUTCOME_TESTS, "rotorcraft env: an unsafe landing reported with cost 0"),
    # deck_env/motion: loaders, units, time grid ------------------------------------------------
    _m("de-io-rad-to-deg-inverted", "deck_env/motion/_units.py",
       '"rad": 180.0 / math.pi}', '"rad": math.pi / 180.0}', DE_UNIT_TESTS,
       "units: radians converted to degrees by the inverse factor"),
    _m("de-io-ft-to-m-inverted", "deck_env/motion/_units.py",
       '_LENGTH_TO_M = {"m": 1.0, "ft": 0.3048}', '_LENGTH_TO_M = {"m": 1.0, "ft": 1 / 0.3048}',
       DE_UNIT_TESTS, "units: feet converted to metres by the inverse factor"),
    _m("de-io-max-gap-ignored", DE_VALID,
       "return MAX_GAP_PERIODS * step if max_gap_s is None else float(max_gap_s)",
       "return MAX_GAP_PERIODS * step", DE_GAP_TESTS,
       "loader: the max_gap_s argument ignored (the default bound always)"),
    _m("de-io-resample-drops-last", DE_VALID,
       "m = int(math.floor((t[-1] - t[0]) / step + 1e-9)) + 1",
       "m = int(math.floor((t[-1] - t[0]) / step + 1e-9))", DE_GAP_TESTS,
       "loader: resampling drops the last grid sample"),
    _m("de-io-nominal-step-with-gaps", DE_VALID, "    core = dt[dt <= 1.5 * med]\n",
       "    core = dt\n", DE_NOMINAL_TESTS,
       "loader: gaps counted in the nominal step (the resampled rate wrong)"),
    _m("de-io-snap-offset-ignored", DE_VALID, "grid = (t[0] + off) + k * s",
       "grid = t[0] + k * s", DE_SNAP_TESTS,
       "loader: snapped timestamps anchored at the first (jittered) sample, not the median "
       "offset"),
    # -- predictor/conformal: the use a calibration holds for, the adaptive scale (issue 24) ---
    _m("conf-use-cadence-longer-only", "predictor/conformal/_use.py", "        if n != step:",
       "        if n > step:", ("tests/predictor/conformal/test_use.py::"
                               "test_another_cadence_warns_once_naming_both",),
       "use check: updates shorter than the calibrated step not reported"),
    _m("conf-use-fresh-update-unseen", "predictor/conformal/_use.py",
       "            if self.updates_since_fit:", "            if False:",
       ("tests/predictor/conformal/test_use.py::"
        "test_a_fresh_calibration_warns_after_an_update_not_after_refits",),
       "use check: a fresh-fit calibration used in real time not reported"),
    _m("conf-fresh-residuals-updated", "predictor/conformal/_fitting.py",
       'mode="update" if use == "realtime" else "refit")', 'mode="update")',
       ("tests/predictor/conformal/test_use.py::"
        "test_fresh_residuals_are_fresh_fits_and_differ_from_real_time_ones",),
       "calibrate(use='fresh') collects real-time residuals"),
    _m("conf-adapt-miss-sign", "predictor/conformal/_adaptive.py",
       "err_sum[idx] += miss - self.alpha", "err_sum[idx] += self.alpha - miss",
       ("tests/predictor/conformal/test_adaptive.py::"
        "test_factor_rises_on_misses_and_falls_on_hits_at_the_stated_rate",),
       "adaptive scale: narrows after a miss, widens after a hit"),
    _m("conf-adapt-stale-target-scored", "predictor/conformal/_adaptive.py",
       "seen = pos >= 0", "seen = pos >= -np.inf",
       ("tests/predictor/conformal/test_adaptive.py::"
        "test_a_target_older_than_the_window_is_not_scored",),
       "adaptive scale: a target that left the window scored against the window's first sample"),
    _m("conf-adapt-factor-unused", "predictor/conformal/__init__.py",
       "        return self.scale_ if a is None else self.scale_ * a.factor(flat)",
       "        return self.scale_", ("tests/predictor/conformal/test_adaptive.py::"
                                     "test_without_adapt_rate_nothing_is_learned_and_intervals_"
                                     "are_unchanged",),
       "adaptive scale: learned but not applied to the intervals"),
    # -- agents: policy and SB3 selection, the SB3 loader, the Ray engine, reports and verdicts
    # (issue 26; helper B adds here) ----------------------------------------------------------
    # policy_training.py: the checkpoint selection on validation, the splits, the owned settings
    _m("pt-returns-last-checkpoint", PT, "    model.policy.load_state_dict(best_state)\n",
       "    pass\n", AG_POLICY_SELECT,
       "train_policy: the policy returned (and saved) is the last checkpoint, not the selected "
       "one"),
    _m("pt-tie-takes-the-later", PT, "if self.best is None or score < self.best[0]:",
       "if self.best is None or score <= self.best[0]:", AG_POLICY_SELECT,
       "policy selection: a tie goes to the later checkpoint (the docstring: the earlier)"),
    _m("pt-rule-swapped", PT, 'score = cost.high if select == "upper" else cost.value',
       'score = cost.value if select == "upper" else cost.high', AG_POLICY_FIXTURE,
       "policy selection: the 'upper' rule ranks checkpoints by the point estimate"),
    _m("pt-trains-on-validation", PT, 'obs_kwargs = dict(env_kwargs, split="train")',
       'obs_kwargs = dict(env_kwargs, split="validation")', AG_POLICY_SELECT,
       "train_policy: trains on the validation split (the split it selects on)"),
    _m("pt-selects-on-train", PT, 'val_kwargs = dict(env_kwargs, split="validation")',
       'val_kwargs = dict(env_kwargs, split="train")', AG_POLICY_SELECT,
       "train_policy: checkpoints selected on the train split"),
    _m("pt-split-accepted", PT,
       'clash = sorted(k for k in env_kwargs if k == "split" or k.startswith("reward_"))',
       'clash = sorted(k for k in env_kwargs if k.startswith("reward_"))', AG_POLICY_ARGS,
       "train_policy: a caller's split accepted (and silently overridden)"),
    _m("pt-final-checkpoint-unseen", PT,
       '            if not self.curve or self.curve[-1]["timesteps"] != self.num_timesteps:\n',
       '            if not self.curve:\n', AG_POLICY_SELECT,
       "policy selection: the final checkpoint never evaluated when eval_freq does not divide "
       "the budget"),
    _m("pt-eval-freq-per-env", PT, "max(0, eval_freq // n_envs)", "max(0, eval_freq)",
       AG_POLICY_SELECT, "policy selection: eval_freq counted per env (n_envs times too rare)"),
    _m("pt-reward-budget-dropped", PT, '"reward_budget_exhausted": -costs.c_budget}',
       '"reward_budget_exhausted": 0.0}', ("tests/agents/test_policy.py::"
                                           "test_cost_rewards_mirror_every_cost_term",),
       "cost_rewards: an exhausted budget is free in training (the return is no longer -cost)"),
    # sb3.py: the EvalCallback's split and seeds, the result, the default logger
    _m("sb3-eval-keeps-callers-split", S3, '        eval_kwargs["split"] = "validation"\n',
       '        eval_kwargs.setdefault("split", "validation")\n', AG_SB3_EVAL,
       "sb3.train: the EvalCallback selects on the split the caller gave (e.g. test)"),
    _m("sb3-trains-on-test-by-default", S3, '        train_kwargs.setdefault("split", "train")\n',
       '        train_kwargs.setdefault("split", "test")\n', AG_SB3_EVAL,
       "sb3.train: training envs default to the test split"),
    _m("sb3-eval-seed-is-the-training-seed", S3,
       "eval_seed = (VALIDATION_SEEDS[0] if env_id in DECK_ENV_IDS else 1_000_000) + seed",
       "eval_seed = seed", AG_SB3_EVAL,
       "sb3.train: the evaluation env seeded like the training env (not from the validation "
       "seeds)"),
    _m("sb3-eval-freq-per-env", S3, "eval_freq=max(1, int(eval_freq) // n_envs),",
       "eval_freq=max(1, int(eval_freq)),", AG_SB3_EVAL,
       "sb3.train: eval_freq counted per env (n_envs times too rare)"),
    _m("sb3-best-reward-is-the-last", S3, "                else float(eval_cb.best_mean_reward),",
       "                else float(eval_cb.last_mean_reward),", AG_SB3_EVAL,
       "sb3.train: the config's best evaluation reward is the last one"),
    _m("sb3-returns-the-last-model", S3, "        model.policy.load_state_dict(keeper.state)",
       "        pass", AG_SB3_EVAL,
       "sb3.train: the last model returned and saved, not the one the evaluation selected"),
    _m("sb3-default-logger-writes-tmp", S3,
       "        if getattr(model, \"tensorboard_log\", None) is None:\n",
       "        if False:\n", AG_SB3_TMP,
       "sb3: learn() without a log dir leaves an empty SB3-<date> folder in the temp folder"),
    _m("sb3-load-env-kwargs-disagree", S3, "        if to_jsonable(value) != saved[key]:\n",
       "        if False:\n", AG_SB3_KWARGS,
       "sb3.load: env_kwargs that contradict the model's config accepted"),
    _m("sb3-load-algo-disagree", S3,
       'if algo is not None and str(algo).lower() != str(config.get("algo", "")).lower():',
       "if False:", AG_SB3_AGREE, "sb3.load: an algo that contradicts the config accepted"),
    # sb3_zip.py: the safe loader
    _m("zip-duplicate-members", ZP, "dupes = sorted({n for n in names if names.count(n) > 1})",
       "dupes = sorted({n for n in names if names.count(n) > 2})", AG_ZIP_TWICE,
       "safe loader: a zip holding a member twice (which copy does SB3 read?) accepted"),
    _m("zip-dunder-data", ZP,
       'odd = sorted(k for k in data if k in _NEVER_SAVED or (k.startswith("__") and '
       'k.endswith("__")))', "odd = sorted(k for k in data if k in _NEVER_SAVED)", AG_ZIP_DUNDER,
       "safe loader: a data entry named __dict__/__class__ copied onto the model"),
    _m("zip-type-marker-unchecked", ZP,
       'if expected is not None and entry.get(":type:") not in expected:',
       'if expected is not None and entry.get(":type:") is None:', AG_ZIP_TYPE,
       "safe loader: a serialized entry recorded as another type accepted"),
    _m("zip-buffer-module-unchecked", ZP, "        if module not in _BUFFER_MODULES:\n",
       "        if module is None:\n", AG_ZIP_BUFFER,
       "safe loader: a buffer class from any module accepted"),
    _m("zip-json-depth-limit", ZP, "    if _json_depth(value) > MAX_JSON_DEPTH:\n",
       "    if _json_depth(value) >= MAX_JSON_DEPTH:\n", AG_ZIP_DEPTH,
       "safe loader: JSON nested exactly to the limit refused"),
    _m("zip-nested-path-unseen", ZP, "            elif is_path_like(v):\n",
       "            elif False:\n", AG_ZIP_PATHS,
       "model config: a file path nested in an env setting accepted"),
    # registry.py
    _m("reg-risk-window-dropped", RG,
       'kw = {k: v for k, v in threshold_params.items() if k == "decision_window_s"}',
       "kw = {}", AG_MAKE, "make_agent: risk-aware's decision_window_s silently dropped"),
    _m("reg-energy-margin-dropped", RG, "        return EnergyIndexAgent(margin=margin)\n",
       "        return EnergyIndexAgent()\n", AG_MAKE,
       "make_agent: the energy-index margin silently dropped"),
    _m("reg-plugin-half-agent-unwrapped", RG,
       'if all(callable(getattr(obj, m, None)) for m in ("reset", "bind")):',
       'if any(callable(getattr(obj, m, None)) for m in ("reset", "bind")):', AG_PLUGIN,
       "plug-in agent: one with reset but no bind used unwrapped (the harness's bind fails)"),
    _m("reg-plugin-act-unchecked", RG, '    if not callable(getattr(obj, "act", None)):\n',
       "    if False:\n", AG_PLUGIN, "plug-in agent: an object without act(obs) accepted"),
    # risk_aware.py, energy_index.py, oracle.py: the rules at their edges
    _m("ra-equal-risk-waves-off", RA, "if p > self.alpha and p_wo < p:",
       "if p > self.alpha and p_wo <= p:", AG_RISK,
       "risk-aware: waves off into a wave-off as risky as the landing"),
    _m("ra-window-edge-excluded", RA, 'if f["time_to_go"] > self.decision_window_s:',
       'if f["time_to_go"] >= self.decision_window_s:', AG_RISK,
       "risk-aware: no wave-off exactly at the decision window's start"),
    _m("ra-bolter-contact-edge", RA,
       "if self.wave_off_long and self.zone_x_max is not None and p_wo < 0.5:",
       "if self.wave_off_long and self.zone_x_max is not None and p_wo <= 0.5:", AG_RISK,
       "risk-aware: a predicted bolter waved off with an even chance of meeting the deck"),
    _m("ra-bolter-deviation-sign", RA,
       'x = f["pred_touchdown_x"] + f["glidepath_dev"] / self.tan_gs',
       'x = f["pred_touchdown_x"] - f["glidepath_dev"] / self.tan_gs', AG_RISK,
       "risk-aware: the glidepath deviation corrects the touchdown the wrong way"),
    _m("ei-threshold-strict", EI, "below = self.index(obs) <= self.threshold",
       "below = self.index(obs) < self.threshold", AG_ENERGY,
       "energy index: an index exactly at the threshold counts as too energetic"),
    _m("ei-run-not-reset", EI, "self._run = self._run + 1 if below else 0",
       "self._run = self._run + 1 if below else self._run", AG_ENERGY,
       "energy index: a rough step does not restart the dwell"),
    _m("ei-dwell-one-short", EI, "need = int(math.floor(self.dwell_s / dt + 1e-9)) + 1",
       "need = int(math.floor(self.dwell_s / dt + 1e-9))", AG_ENERGY,
       "energy index: the dwell one step short"),
    _m("ei-sink-equal-descent", EI, "if sink is not None and rate is not None and sink <= rate:",
       "if sink is not None and rate is not None and sink < rate:", AG_ENERGY,
       "energy index: max_sink_rate equal to the descent rate accepted (a zero heave limit)"),
    _m("ei-heave-limit-margin", EI, 'l_vz = lim["max_sink_rate"] - lim["descent_rate"]',
       'l_vz = lim["max_sink_rate"]', AG_ENERGY,
       "energy index: the heave limit ignores the aircraft's own descent rate"),
    _m("or-rotorcraft-land-on-abort-rank", OR,
       "return 1 if self.rank(env.oracle_outcome()) == 0 else CONTINUE",
       "return 1 if self.rank(env.oracle_outcome()) <= 1 else CONTINUE", AG_ORACLE,
       "oracle (rotorcraft): lands when landing would merely time out or abort"),
    _m("or-rotorcraft-abort-not-better", OR,
       "if go_on > 0 and self.rank(env.oracle_abort_outcome()) < go_on:",
       "if go_on > 0:", AG_ORACLE,
       "oracle (rotorcraft): aborts even when the abort is no better than going on"),
    _m("or-fixed-wing-wave-off-not-better", OR,
       "return WAVE_OFF if self.rank(self.env.oracle_wave_off_outcome()) < stay else CONTINUE",
       "return WAVE_OFF", AG_ORACLE,
       "oracle: waves off whenever landing is not a trap, even into a worse wave-off"),
    # evaluation.py and the Ray worker: pairing, seeds, the worker's env cache
    _m("ev-pairing-seeds-unchecked", EV,
       "    if [e.seed for e in a] != [e.seed for e in b]:\n", "    if len(a) != len(b):\n",
       AG_PAIRED, "paired difference: episodes of different seeds paired"),
    _m("ev-n-episodes-beyond-seeds", EV, "        if n_episodes > len(seeds):\n",
       "        if n_episodes > len(seeds) + 1:\n", AG_SEEDS,
       "resolve_seeds: one episode more than the seeds given is silently one fewer"),
    _m("ray-worker-envs-by-id-only", EV, "        key = _env_key(kw, env_id)\n",
       "        key = repr(env_id)\n", AG_WORKER_ENVS,
       "env cache: keyed by env id only (a Ray worker's second predictor gets the first "
       "predictor's env)"),
    _m("ray-worker-cache-dir-relative", RT,
       "    kw[\"cache_dir\"] = str(Path(where if where is not None else default_cache_dir())\n"
       "                          .expanduser().resolve())",
       "    kw[\"cache_dir\"] = str(Path(where if where is not None else default_cache_dir()))",
       AG_RAY_UNITS, "Ray: a relative cache_dir sent to the workers (each trial's own folder)"),
    _m("ray-trained-file-escapes", RE,
       'if head == "model_eval" and tail and "/" not in tail and tail not in ("..", "."):',
       'if head == "model_eval" and tail:', AG_RAY_UNITS,
       "Ray training: a trial's file named model_eval/../x written outside the eval folder"),
    _m("ray-seeds-duplicates", RE, "    if len(set(out)) != len(out):\n", "    if False:\n",
       AG_RAY_UNITS, "Ray training: a seed given twice trains twice into one file"),
    # reports and decisions: the target sentences, the best deployable predictor
    _m("rep-policy-tie-meets-target", RP, '    met = target.outcome == "cheaper"\n',
       '    met = target.outcome != "costlier"\n', AG_REPORTS,
       "policy report: a tie with the best threshold reported as the target met"),
    _m("rep-foresight-touching-zero", RP, "    apart = d.low > 0 or d.high < 0\n",
       "    apart = d.low >= 0 or d.high <= 0\n", AG_REPORTS,
       "foresight target: an unsafe-landing interval touching 0 counted as separated"),
    _m("rep-foresight-cost-ignored", RP,
       '    met = cost.outcome in ("cheaper", "costlier") or apart\n', "    met = apart\n",
       AG_REPORTS, "foresight target: a cost separation alone not counted as met"),
    _m("dec-best-chosen-on-test", DC,
       'key=lambda p: bench.predictors[p].selected_validation.summary["expected_cost"].value)',
       'key=lambda p: bench.predictors[p].test_selected.summary["expected_cost"].value)',
       AG_REPORTS, "best deployable predictor chosen on the test split"),
    _m("dec-oracle-deployable", DC, '    return [p for p in bench.predictors if p != "oracle"]\n',
       "    return list(bench.predictors)\n", AG_REPORTS,
       "the true future counted as a deployable predictor"),
    _m("verd-rank-costliest-first", VD, "order = sorted(costs, key=lambda k: (costs[k], k))",
       "order = sorted(costs, key=lambda k: (-costs[k], k))", VERDICT_TESTS,
       "ranking: the costliest ranked first"),
    _m("verd-rank-touching-not-tied", VD,
       "tied = rank == 1 or (d is not None and d.low <= 0 <= d.high)",
       "tied = rank == 1 or (d is not None and d.low < 0 < d.high)", VERDICT_TESTS,
       "ranking: an interval touching 0 not a tie with the cheapest"),
    _m("rc-ladder-tie-separates", "agents/benchmark/rotorcraft.py",
       '        separated &= v.outcome == "cheaper"\n',
       '        separated &= v.outcome != "costlier"\n', AG_RC_TARGETS,
       "rotorcraft ladder: neighbours that tie counted as separated (target met)"),
    _m("rc-ladder-cheapest-first", "agents/benchmark/rotorcraft.py",
       "order = sorted(mean, key=lambda k: (-mean[k], k))",
       "order = sorted(mean, key=lambda k: (mean[k], k))", AG_RC_TARGETS,
       "rotorcraft ladder: ordered cheapest first (each agent against the next costlier one)"),
    _m("rc-target-tie-met", "agents/benchmark/rotorcraft.py",
       '        met = v.outcome == "cheaper"\n', '        met = v.outcome != "costlier"\n',
       AG_RC_TARGETS, "rotorcraft target (issue 15): a tie with the Energy Index reported as met"),
    _m("timing-target-at-the-limit", "agents/benchmark/cli_timing.py",
       '"target_met": None if default is None else default.wall_s <= TARGET_S,',
       '"target_met": None if default is None else default.wall_s < TARGET_S,',
       ("tests/agents/benchmark/test_cli_timing.py::test_the_target_at_its_threshold",),
       "CLI timing: a run taking exactly the target's time reported as not met"),
    _m("rep-curve-equal-beats", RP, 'beats = sum(p["expected_cost"] < ref for p in curve)',
       'beats = sum(p["expected_cost"] <= ref for p in curve)', AG_REPORTS,
       "policy report: a checkpoint only as cheap as the best threshold counted as beating it"),
    _m("rep-budget-at-the-limit", RP, 'kept = "within" if wall <= POLICY_BUDGET_S else "over"',
       'kept = "within" if wall < POLICY_BUDGET_S else "over"', AG_REPORTS,
       "policy report: a training run of exactly the budget reported as over it"),
    _m("cli-windows-18-refused", "agents/commands/decisions.py",
       "    if any(not 1.0 <= w <= 18.0 for w in windows):\n",
       "    if any(not 1.0 <= w < 18.0 for w in windows):\n", AG_CLI_CHECKS,
       "evaluate: --windows 18 (the groove's end, documented as allowed) refused"),
    _m("cli-at-least-off-by-one", "agents/commands/decisions.py",
       "    if value is not None and value < least:\n",
       "    if value is not None and value <= least:\n", AG_CLI_CHECKS,
       "evaluate: --episodes 1 / --jobs 1 refused"),
    # issue 24 (session 29): the long-window sine, the report's new rows, issue 27's machinery
    _m("sine-anchor-ignored", SS, "            start, basis = self._anchor\n",
       "            start, basis = self.frequencies_, self._basis\n",
       ("tests/predictor/test_sine_summation.py::"
        "test_updates_start_from_the_last_refit_only_when_asked",),
       "warm_start='last_refit': updates start from the previous update (the kernel-unstable "
       "chain)"),
    _m("sweep-origins-own-window", "predictor/benchmark/tuning.py",
       "org = _sweep_origins(s, longest, lt, duration_s, step_s)",
       "org = _sweep_origins(s, longest / 2, lt, duration_s, step_s)",
       ("tests/predictor/benchmark/test_tuning.py::"
        "test_realtime_sweep_scores_every_window_at_the_same_origins",),
       "realtime_sweep: origins not left room for the longest window (configurations unpaired)"),
    _m("sine-long-target-sign", "predictor/benchmark/verdicts.py",
       "        if a - s > SINE_LONG_GAP:", "        if s - a > SINE_LONG_GAP:",
       ("tests/predictor/benchmark/test_longmem.py::"
        "test_the_best_sine_target_compares_sine_long_with_the_ar_at_5_s",),
       "best-sine target: the gap to the AR taken with the wrong sign"),
    _m("online-rows-maturity", "predictor/benchmark/longmem.py",
       'side="right"), before)', 'side="left"), before)',
       ("tests/predictor/benchmark/test_longmem.py::"
        "test_online_rows_equal_the_online_shrunk_predictor",),
       "section 7's online rows: an origin's forecast counted matured one step early"),
    _m("ar-guard-step-limit", "predictor/benchmark/verdicts.py",
       '"met" if w["worst"] < AR_STEP_LIMIT_STD else "NOT met")]',
       '"met" if w["worst"] <= AR_STEP_LIMIT_STD else "NOT met")]',
       ("tests/predictor/benchmark/test_ar_guards.py",),
       "AR step target: an error of exactly the limit called met"),
    _m("noise-futures-swapped", "predictor/benchmark/noise.py",
       '"true": {n: f - fut_t for n, f in forecasts.items()},',
       '"true": {n: f - fut_m for n, f in forecasts.items()},',
       ("tests/predictor/benchmark/test_noise.py",),
       "section 10: skill against the true future scored against the measured one"),
    _m("adaptive-off", "predictor/benchmark/calibration_use.py",
       "adapt_rate=adapt_rate, adapt_coverage=COVERAGE,",
       "adapt_rate=None, adapt_coverage=COVERAGE,",
       ("tests/predictor/benchmark/test_calibration_use.py",),
       "section 8: the adaptive rows run without the adaptive option"),
    _m("policy-seed-max", "agents/benchmark/policies.py",
       "best = min(range(len(runs)), key=lambda i: (runs[i].validation_score, i))",
       "best = max(range(len(runs)), key=lambda i: (runs[i].validation_score, i))",
       ("tests/agents/benchmark/test_policies.py::"
        "test_each_variants_seed_is_selected_on_validation",),
       "policy benchmark: the worst seed on validation selected"),
    _m("policy-search-max", "agents/benchmark/policy_search.py",
       "i = min(range(len(scored)), key=lambda k: (scored[k][1], k))",
       "i = max(range(len(scored)), key=lambda k: (scored[k][1], k))",
       ("tests/agents/benchmark/test_policy_search.py::"
        "test_serial_search_picks_the_lowest_mean_validation_score",),
       "policy search: the worst grid point selected"),
)


# -- applying mutations -------------------------------------------------------------------------


def mutated_text(text: str, mutation: Mutation) -> str:
    """``text`` with the mutation's snippet replaced; ``ValueError`` unless it occurs once."""
    count = text.count(mutation.snippet)
    if count != 1:
        where = "not found" if count == 0 else f"found {count} times"
        raise ValueError(
            f"mutation {mutation.id!r}: snippet {where} in {mutation.file} (it must occur "
            f"exactly once): {mutation.snippet!r}"
        )
    if mutation.replacement == mutation.snippet:
        raise ValueError(f"mutation {mutation.id!r}: the replacement equals the snippet")
    return text.replace(mutation.snippet, mutation.replacement, 1)


def check_mutations(root: Path, mutations: Sequence[Mutation]) -> None:
    """Every mutation applies to the tree at ``root`` (unique ids, files present, snippets
    unique); raises ``ValueError`` listing every problem."""
    problems = []
    seen: set[str] = set()
    for m in mutations:
        if m.id in seen:
            problems.append(f"duplicate mutation id {m.id!r}")
        seen.add(m.id)
        path = root / m.file
        if not path.is_file():
            problems.append(f"mutation {m.id!r}: no file {m.file}")
            continue
        try:
            mutated_text(path.read_text(encoding="utf-8"), m)
        except ValueError as exc:
            problems.append(str(exc))
        if not m.tests:
            problems.append(f"mutation {m.id!r}: no tests selected")
        for sel in m.tests:
            if not (root / sel.split("::")[0]).exists():
                problems.append(f"mutation {m.id!r}: test selection {sel} does not exist")
    if problems:
        raise ValueError("bad mutation list:\n  " + "\n  ".join(problems))


def copy_tree(src: Path, dst: Path) -> Path:
    """Copy the working tree ``src`` (uncommitted changes included) to ``dst``, without VCS,
    virtualenvs and caches (:data:`COPY_IGNORE`)."""
    shutil.copytree(src, dst, ignore=shutil.ignore_patterns(*COPY_IGNORE), symlinks=True)
    return dst


class MutatedFile:
    """Context manager: the mutation applied to the copy at ``root``, restored on exit."""

    def __init__(self, root: Path, mutation: Mutation) -> None:
        self.path = root / mutation.file
        self.mutation = mutation
        self.original: str | None = None

    def __enter__(self) -> Path:
        self.original = self.path.read_text(encoding="utf-8")
        self.path.write_text(mutated_text(self.original, self.mutation), encoding="utf-8")
        return self.path

    def __exit__(self, *exc: object) -> None:
        if self.original is not None:
            self.path.write_text(self.original, encoding="utf-8")


# -- running the tests --------------------------------------------------------------------------


def _test_env(root: Path, cache_dir: Path) -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(root)
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    env["DECK_LANDING_CACHE"] = str(cache_dir)
    # a mutation's selection runs in full: the tests marked slow too (tests/conftest.py, which
    # the default run deselects them by; an environment variable, not --run-slow, since a
    # repository without that conftest would refuse the option)
    env["DECK_LANDING_RUN_SLOW"] = "1"
    # nor may a caller's pytest options (a -m deselecting, -n spreading over workers) change it
    env.pop("PYTEST_ADDOPTS", None)
    # the copy lives elsewhere, so tests/conftest.py's default path to the shared data (beside
    # the repository) would miss it: point it at the original's, where that exists
    if "DECK_LANDING_SHARED_DATA" not in env:
        shared = REPO.parent / "shared" / "data"
        if shared.is_dir():
            env["DECK_LANDING_SHARED_DATA"] = str(shared)
    return env


def run_pytest(root: Path, tests: Sequence[str], timeout_s: float,
               python: str = sys.executable) -> tuple[int | None, float, str]:
    """Run ``pytest -x`` on ``tests`` in ``root``; returns (exit code or None on timeout,
    seconds, output). A timed-out run's whole process group (spawned workers too) is killed.
    The tests run serially in one process (``-p no:xdist``: no pytest-xdist workers, whatever a
    configuration asks), so ``-x`` stops at the first failure and the time is the tests' own,
    and in full, slow ones included (``_test_env``)."""
    cmd = [python, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", "-p", "no:xdist",
           *tests]
    with tempfile.TemporaryDirectory(prefix="mutation-cache-") as cache:
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, cwd=root, env=_test_env(root, Path(cache)),
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                start_new_session=True)
        try:
            out, _ = proc.communicate(timeout=timeout_s)
            code: int | None = proc.returncode
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            out, _ = proc.communicate()
            code = None
        return code, time.perf_counter() - t0, out or ""


def _first_failure(output: str) -> str:
    for line in output.splitlines():
        if line.startswith(("FAILED ", "ERROR ")):
            return line.split(" - ")[0]
    lines = [ln for ln in output.splitlines() if ln.strip()]
    return lines[-1] if lines else ""


def verdict(returncode: int | None) -> str:
    """The verdict of a pytest exit code on a mutant (``None``: timed out)."""
    if returncode is None:
        return "timeout"
    if returncode == 0:
        return "survived"
    if returncode in (1, 2):  # tests failed / collection failed (the baseline collected)
        return "killed"
    return "error"


def run_mutation(root: Path, mutation: Mutation, timeout_s: float,
                 python: str = sys.executable) -> Outcome:
    """Apply ``mutation`` to the copy at ``root``, run its tests, restore the file."""
    with MutatedFile(root, mutation):
        code, seconds, out = run_pytest(root, mutation.tests, timeout_s, python)
    v = verdict(code)
    detail = "" if v == "survived" else _first_failure(out)
    if v == "timeout":
        detail = f"timed out after {timeout_s:.0f} s"
    return Outcome(mutation, v, code, seconds, detail)


def run_all(mutations: Sequence[Mutation], source: Path = REPO, timeout_s: float | None = None,
            python: str = sys.executable,
            log: Callable[[str], None] = print,
            jobs: int = 1) -> tuple[list[Outcome], dict[str, float]]:
    """Copy ``source`` to a temporary directory, check the unmutated selections pass, then
    run every mutation; returns the outcomes (in the list's order) and each selection's
    baseline seconds.

    ``timeout_s``: per-mutation limit (``None``: 5 x the selection's baseline, at least 60 s).
    ``jobs``: how many selections run at once, each on its own copy of the tree (one mutation
    per copy at a time); the baselines run the same way, so a timeout measured against them
    reflects the same sharing of the cores.
    """
    check_mutations(source, mutations)
    selections = list(dict.fromkeys(m.tests for m in mutations))
    jobs = max(1, int(jobs))
    with tempfile.TemporaryDirectory(prefix="mutation-test-") as tmp:
        copies: queue.Queue[Path] = queue.Queue()
        for j in range(min(jobs, max(len(selections), len(mutations), 1))):
            copies.put(copy_tree(source, Path(tmp) / f"repo-{j}"))

        def on_a_copy(work: Callable[[Path], Any]) -> Any:
            root = copies.get()
            try:
                return work(root)
            finally:
                copies.put(root)

        with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
            runs = pool.map(lambda sel: on_a_copy(
                lambda root: run_pytest(root, sel, timeout_s or 1800.0, python)), selections)
            baseline: dict[str, float] = {}
            for sel, (code, seconds, out) in zip(selections, runs, strict=True):
                key = " ".join(sel)
                if code != 0:
                    raise RuntimeError(
                        f"the unmutated tests fail (exit {code}), fix them first: {key}\n"
                        + "\n".join(out.splitlines()[-15:])
                    )
                baseline[key] = seconds
                log(f"baseline {seconds:5.1f} s  {key}")
            outcomes: list[Outcome | None] = [None] * len(mutations)
            bar = _progress(len(mutations))
            try:
                futures = {}
                for i, m in enumerate(mutations):
                    limit = timeout_s or max(60.0, 5.0 * baseline[" ".join(m.tests)])
                    futures[pool.submit(on_a_copy, functools.partial(
                        _run_on, mutation=m, timeout_s=limit, python=python))] = i
                for done, fut in enumerate(concurrent.futures.as_completed(futures), 1):
                    i = futures[fut]
                    o = fut.result()
                    outcomes[i] = o
                    bar.update(1)
                    log(f"[{done}/{len(mutations)}] {o.verdict:8s} {o.seconds:5.1f} s  "
                        f"{o.mutation.id}" + (f"  ({o.detail})" if o.detail else ""))
            finally:
                bar.close()
    return [o for o in outcomes if o is not None], baseline


def _run_on(root: Path, *, mutation: Mutation, timeout_s: float, python: str) -> Outcome:
    return run_mutation(root, mutation, timeout_s, python)


def _progress(total: int):
    from tqdm.auto import tqdm

    return tqdm(total=total, desc="mutations", unit="mut", disable=not sys.stderr.isatty(),
                leave=False)


# -- the report ---------------------------------------------------------------------------------


def kill_rates(outcomes: Iterable[Outcome]) -> dict[str, tuple[int, int]]:
    """``{file: (killed, counted)}`` (errors are not counted), plus ``"total"``."""
    rates: dict[str, list[int]] = {}
    for o in outcomes:
        if o.verdict == "error":
            continue
        for key in (o.mutation.file, "total"):
            r = rates.setdefault(key, [0, 0])
            r[0] += o.killed
            r[1] += 1
    total = rates.pop("total", [0, 0])
    out = {k: (v[0], v[1]) for k, v in sorted(rates.items())}
    out["total"] = (total[0], total[1])
    return out


def _pct(k: int, n: int) -> str:
    return f"{100 * k / n:.0f} %" if n else "n/a"


def _code(s: str) -> str:
    return "`" + s.replace("`", "'").replace("\n", "\\n").replace("|", "\\|") + "`"


def render_report(outcomes: Sequence[Outcome], command: str, date: str, revision: str,
                  seconds: float) -> str:
    """docs/testing.md: kill rate per module, survivors, every mutation's verdict."""
    rates = kill_rates(outcomes)
    k, n = rates["total"]
    errors = [o for o in outcomes if o.verdict == "error"]
    lines = [
        "# Mutation testing",
        "",
        f"Generated by `{command}` on {date} at revision {revision} in {seconds / 60:.1f} "
        "minutes; regenerate it, never edit it by hand.",
        "",
        "Each mutation is a small plausible bug planted, one at a time, in a temporary copy of "
        "the repository (`scripts/mutation_test.py`, which lists them); the tests selected for "
        "it then run there (`pytest -x`, with a timeout). *Killed*: a test failed (or the "
        "mutant did not import, or timed out); *survived*: every selected test passed.",
        "",
        f"**{k} of {n} mutations killed ({_pct(k, n)}).**"
        + (f" {len(errors)} could not be run (errors, not counted)." if errors else ""),
        "",
        "## Kill rate per module",
        "",
        "| module | mutations | killed | survived | kill rate |",
        "|---|---:|---:|---:|---:|",
    ]
    for key, (kk, nn) in rates.items():
        name = "**total**" if key == "total" else f"`{key}`"
        lines.append(f"| {name} | {nn} | {kk} | {nn - kk} | {_pct(kk, nn)} |")
    survivors = [o for o in outcomes if o.verdict == "survived"]
    lines += ["", "## Survivors", ""]
    if survivors:
        lines += ["Each is a bug no selected test notices: a missing test, or an equivalent "
                  "mutant (say which when closing it).", ""]
        for o in survivors:
            m = o.mutation
            lines.append(f"- `{m.id}` (`{m.file}`): {m.description}; "
                         f"{_code(m.snippet)} -> {_code(m.replacement)}"
                         + (f". Investigated: {m.note}." if m.note else ""))
    else:
        lines.append("None.")
    if errors:
        lines += ["", "## Errors", ""]
        lines += [f"- `{o.mutation.id}`: exit {o.returncode}: {o.detail}" for o in errors]
    lines += ["", "## All mutations", "",
              "| mutation | module | what it plants | verdict | time | first failure |",
              "|---|---|---|---|---:|---|"]
    for o in outcomes:
        m = o.mutation
        lines.append(f"| `{m.id}` | `{m.file}` | {m.description} | {o.verdict} | "
                     f"{o.seconds:.1f} s | {o.detail.replace('|', '/')} |")
    lines += ["", "Test selections:", ""]
    for sel in dict.fromkeys(o.mutation.tests for o in outcomes):
        ids = ", ".join(f"`{o.mutation.id}`" for o in outcomes if o.mutation.tests == sel)
        lines.append(f"- {' '.join(sel)}: {ids}")
    return "\n".join(lines) + "\n"


def _revision(root: Path) -> str:
    try:
        rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=root, text=True,
                             capture_output=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                               cwd=root, text=True, capture_output=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return f"`{rev}`" + (" with uncommitted changes" if dirty.strip() else "")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output", default=None,
                    help=f"report path (default {DEFAULT_REPORT.relative_to(REPO)}; a --only "
                         "run writes no report unless -o is given)")
    ap.add_argument("--only", default=None, help="comma-separated mutation ids to run")
    ap.add_argument("--timeout", type=float, default=None,
                    help="seconds per mutation (default 5 x the selection's baseline, >= 60)")
    ap.add_argument("--list", action="store_true", help="list the mutations and exit")
    ap.add_argument("--jobs", type=int, default=1,
                    help="mutations run at once, each on its own copy of the tree (default 1; "
                         "the timings in the report are then measured with the cores shared)")
    args = ap.parse_args(argv)

    mutations = list(MUTATIONS)
    if args.only:
        wanted = [s.strip() for s in args.only.split(",") if s.strip()]
        known = {m.id for m in mutations}
        unknown = [w for w in wanted if w not in known]
        if unknown:
            ap.error(f"unknown mutation id(s) {unknown}; see --list")
        mutations = [m for m in mutations if m.id in wanted]
    if args.list:
        for m in mutations:
            print(f"{m.id:28s} {m.file:28s} {m.description}")
        return 0
    output = Path(args.output) if args.output else (None if args.only else DEFAULT_REPORT)
    if output is not None:  # check the output path before the long work
        parent = output.resolve().parent
        if not parent.is_dir() or not os.access(parent, os.W_OK):
            ap.error(f"cannot write the report to {output}: {parent} is not a writable folder")
    check_mutations(REPO, mutations)

    def log(msg: str) -> None:
        from tqdm.auto import tqdm

        tqdm.write(msg, file=sys.stderr)

    t0 = time.perf_counter()
    if args.jobs < 1:
        ap.error(f"--jobs must be at least 1, got {args.jobs}")
    outcomes, _ = run_all(mutations, REPO, args.timeout, log=log, jobs=args.jobs)
    elapsed = time.perf_counter() - t0
    k, n = kill_rates(outcomes)["total"]
    print(f"{k} of {n} mutations killed ({_pct(k, n)})")
    for o in outcomes:
        if o.verdict in ("survived", "error"):
            print(f"  {o.verdict}: {o.mutation.id} ({o.mutation.file}): {o.mutation.description}")
    if output is not None:
        from predictor._lib.atomic_io import atomic_write_text

        argv_shown = sys.argv[1:] if argv is None else list(argv)
        command = shlex.join(["python", "scripts/mutation_test.py", *argv_shown])
        date = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d")
        atomic_write_text(output, render_report(outcomes, command, date, _revision(REPO),
                                                elapsed))
        print(f"wrote {output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
