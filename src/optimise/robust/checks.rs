//! The checks of a robust evaluation run only where its score looks
//! (issue 24): a design's score reads the required window's speeds, and
//! only when all of them are stable the speeds outward from it, one grid
//! step a side, up to the first unstable speed each way. Every other speed
//! of the grid cannot change the score, so it is not run.
//!
//! Each check (scenario, start, speed) is a pure function of its case,
//! speed and start state, so a check run here has the bits it has in the
//! full grid ([`run_scenario`](super::run_scenario)); the score is the
//! score of the full grid, only [`RobustScore::analyses`] counts the point
//! analyses actually run. A run-up/run-down path ([`Continuation::Path`])
//! hands its state along the whole grid, so a path start runs its whole
//! path when any of its speeds is needed. [`run_scenario`](super::run_scenario)
//! (certification, shards) is the same mechanism asked for every speed.

use super::plan::{path, random_point, StartJob};
use super::{scenario_case, Continuation, RobustPlan, RobustSpec};
use crate::analysis::InitialState;
use crate::optimise::DesignVar;
use crate::study::{Case, Knob, KnobError};
use crate::sweep::{knob_point, PointFailure, PointOutcome};
use rayon::prelude::*;

/// The outcomes of a plan's checks, run so far: `runs[k][i]` for run
/// `k = scenario * starts + start` at grid speed `i`.
pub struct Outcomes {
    runs: Vec<Vec<Option<PointOutcome>>>,
}

impl Outcomes {
    /// Every check of a plan, as [`run_scenario`](super::run_scenario)
    /// returns them per scenario (starts x speeds, start by start).
    pub fn full(plan: &RobustPlan, per: &[Vec<PointOutcome>]) -> Outcomes {
        let n = plan.grid.len().max(1);
        Outcomes {
            runs: per
                .iter()
                .flat_map(|p| p.chunks(n).map(|c| c.iter().cloned().map(Some).collect()))
                .collect(),
        }
    }

    /// The outcome of run `k` at speed `i`. The score reads only checks the
    /// evaluation ran (module docs); reading another is a bug, not an
    /// input error.
    pub(super) fn at(&self, k: usize, i: usize) -> &PointOutcome {
        self.runs[k][i]
            .as_ref()
            .expect("a robust score reads only the checks its evaluation ran")
    }

    /// Runs (scenario x start).
    pub(super) fn runs(&self) -> usize {
        self.runs.len()
    }

    /// Every check, run by run (each in grid order), flattened; all must
    /// have run.
    pub(super) fn into_flat(self) -> Vec<PointOutcome> {
        self.runs
            .into_iter()
            .flatten()
            .map(|o| o.expect("every check of the grid run"))
            .collect()
    }
}

/// A plan's checks, run on demand ([`Checks::ensure`]).
pub(super) struct Checks<'a> {
    plan: &'a RobustPlan,
    /// Each scenario's case, or why its values cannot be set.
    cases: Vec<Result<Case, KnobError>>,
    seed: u64,
    /// The equilibrium start's outcome per scenario and speed (also the
    /// neighbours' start states).
    eq: Vec<Vec<Option<PointOutcome>>>,
    out: Outcomes,
    /// Point analyses run.
    analyses: usize,
}

/// One point analysis to run.
#[derive(Clone, Copy)]
enum Task {
    /// The equilibrium start of scenario `s` at speed `i`.
    Eq { s: usize, i: usize },
    /// Start `j` of scenario `s` at speed `i`.
    Job { s: usize, j: usize, i: usize },
}

impl<'a> Checks<'a> {
    /// No check run yet.
    pub(super) fn new(
        case: &Case,
        vars: &[DesignVar],
        r: &'a RobustSpec,
        plan: &'a RobustPlan,
    ) -> Self {
        let (n, m) = (plan.grid.len(), plan.jobs.len());
        let ns = plan.scenarios.len();
        Checks {
            plan,
            cases: plan
                .scenarios
                .iter()
                .map(|sc| scenario_case(case, vars, r, sc))
                .collect(),
            seed: r.seed,
            eq: vec![vec![None; n]; ns],
            out: Outcomes {
                runs: vec![vec![None; n]; ns * m],
            },
            analyses: 0,
        }
    }

    /// Whether start `j` is a run-up or run-down path along the grid.
    fn is_path(&self, j: usize) -> bool {
        self.plan.continuation == Continuation::Path
            && matches!(self.plan.jobs[j], StartJob::Up | StartJob::Down)
    }

    /// The whole path of path start `j` in scenario `s`, in grid order.
    fn whole_path(&self, s: usize, j: usize) -> Vec<PointOutcome> {
        let case = self.cases[s].as_ref().expect("an open scenario");
        let (grid, n) = (&self.plan.grid, self.plan.grid.len());
        if self.plan.jobs[j] == StartJob::Up {
            path(case, grid, 0..n)
        } else {
            path(case, grid, (0..n).rev())
        }
    }

    /// The checks at grid speeds `speeds` in every scenario and from every
    /// start, run where not run yet (in parallel, each a pure function of
    /// its inputs, so the order does not change a bit).
    pub(super) fn ensure(&mut self, speeds: &[usize]) {
        let (n, m) = (self.plan.grid.len(), self.plan.jobs.len());
        // A scenario whose values cannot be set fails every check with why.
        for s in 0..self.cases.len() {
            if let Err(e) = &self.cases[s] {
                let e = e.clone();
                for j in 0..m {
                    for &i in speeds {
                        self.out.runs[s * m + j][i] = Some(Err(PointFailure::Value(e.clone())));
                    }
                }
            }
        }
        // A run-up/run-down path hands its state along the whole grid: a
        // path start needed at any speed runs its whole path.
        let paths: Vec<(usize, usize)> = self
            .open_scenarios()
            .into_iter()
            .flat_map(|s| (0..m).map(move |j| (s, j)))
            .filter(|&(s, j)| {
                self.is_path(j)
                    && speeds
                        .iter()
                        .any(|&i| self.out.runs[s * m + j][i].is_none())
            })
            .collect();
        let done: Vec<Vec<PointOutcome>> = paths
            .par_iter()
            .with_max_len(1)
            .map(|&(s, j)| self.whole_path(s, j))
            .collect();
        for (&(s, j), run) in paths.iter().zip(done) {
            self.analyses += run.len();
            self.out.runs[s * m + j] = run.into_iter().map(Some).collect();
        }
        // The equilibrium first: the neighbour starts begin where it ended.
        let mut eq_tasks = vec![];
        if self.plan.needs_equilibrium() {
            let neighbours = self.plan.continuation == Continuation::Neighbour;
            let mut wanted = vec![false; n];
            for &i in speeds {
                wanted[i] = true;
                if neighbours {
                    wanted[i.saturating_sub(1)] = true;
                    wanted[(i + 1).min(n - 1)] = true;
                }
            }
            for s in self.open_scenarios() {
                eq_tasks.extend(
                    (0..n)
                        .filter(|&i| wanted[i] && self.eq[s][i].is_none())
                        .map(|i| Task::Eq { s, i }),
                );
            }
        }
        self.run_tasks(&eq_tasks);
        let mut job_tasks = vec![];
        for s in self.open_scenarios() {
            for j in 0..m {
                for &i in speeds {
                    if !self.is_path(j) && self.out.runs[s * m + j][i].is_none() {
                        job_tasks.push(Task::Job { s, j, i });
                    }
                }
            }
        }
        self.run_tasks(&job_tasks);
    }

    /// Scenarios whose checks run (a case that can be set).
    fn open_scenarios(&self) -> Vec<usize> {
        (0..self.cases.len())
            .filter(|&s| self.cases[s].is_ok())
            .collect()
    }

    /// Runs `tasks` in parallel and stores their outcomes; a task that only
    /// copies the equilibrium's outcome counts no analysis.
    fn run_tasks(&mut self, tasks: &[Task]) {
        let done: Vec<(Option<PointOutcome>, bool)> = tasks
            .par_iter()
            .with_max_len(1)
            .map(|t| self.compute(*t))
            .collect();
        let m = self.plan.jobs.len();
        for (t, (o, ran)) in tasks.iter().zip(done) {
            self.analyses += usize::from(ran);
            match *t {
                Task::Eq { s, i } => self.eq[s][i] = o,
                Task::Job { s, j, i } => self.out.runs[s * m + j][i] = o,
            }
        }
    }

    /// One task's outcome and whether a point analysis ran for it (the
    /// same calls as [`run_scenario`](super::run_scenario) makes).
    fn compute(&self, t: Task) -> (Option<PointOutcome>, bool) {
        let grid = &self.plan.grid;
        let n = grid.len();
        let (s, i) = match t {
            Task::Eq { s, i } | Task::Job { s, i, .. } => (s, i),
        };
        let case = self.cases[s].as_ref().expect("an open scenario");
        let at = |initial: InitialState, handover: Option<&[f64]>| {
            knob_point(case, Knob::Rpm, initial, grid[i], handover)
        };
        let Task::Job { j, .. } = t else {
            return (Some(at(InitialState::Equilibrium, None)), true);
        };
        let eq = |k: usize| self.eq[s][k].as_ref().expect("the equilibrium runs first");
        let out = match self.plan.jobs[j] {
            StartJob::Kick(0.0) => return (Some(eq(i).clone()), false),
            StartJob::Up | StartJob::Down => {
                let from = if self.plan.jobs[j] == StartJob::Up {
                    i.checked_sub(1)
                } else {
                    Some(i + 1).filter(|&k| k < n)
                };
                match from.map(eq) {
                    Some(Ok(p)) => at(InitialState::Equilibrium, Some(&p.handover)),
                    _ => return (Some(eq(i).clone()), false),
                }
            }
            StartJob::Kick(k) => at(InitialState::kicked(k), None),
            StartJob::Random(k) => random_point(case, grid[i], k, self.seed),
        };
        (Some(out), true)
    }

    /// The checks run so far.
    pub(super) fn outcomes(&self) -> &Outcomes {
        &self.out
    }

    /// The checks run, taken.
    pub(super) fn into_outcomes(self) -> Outcomes {
        self.out
    }

    /// Point analyses run so far.
    pub(super) fn analyses(&self) -> usize {
        self.analyses
    }
}
