//! A planner = typed parameters + a [`Strategy`], driven by one loop.
//!
//! The loop ([`StrategyPlanner::run`]) is the same for every planner: make
//! the [`PlanningContext`], refuse problems whose start or goal is invalid,
//! let the strategy build its search state, then call it once per iteration
//! until the termination condition holds or the strategy says it is done,
//! and close the outcome. Before the first solution an iteration is
//! [`Strategy::search`]; once a solution exists (only when the termination
//! does not stop at the first one) it is [`Strategy::improve`], the
//! planner's anytime phase, which by default searches on.

use std::marker::PhantomData;

use rand_chacha::ChaCha8Rng;

use crate::context::{Outcome, PlanningContext, Refusal};
use crate::params::{self, ParamError, ParamValues, Parameters};
use crate::planner::{Planner, Problem};
use crate::termination::Termination;

/// What the loop does after an iteration.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Flow {
    /// Go on while the termination condition allows.
    Continue,
    /// The strategy has nothing more to do: end the run now.
    Done,
}

/// One planner's algorithm: its search state and what one iteration does.
///
/// All randomness must come from the `rng` handed in, so that a run is
/// determined by the seed, the parameters and an iteration limit.
pub trait Strategy: Sized {
    /// The planner's name, as on the command line (`"st-db-rrt"`).
    const NAME: &'static str;

    /// The planner's typed parameters.
    type Params: Parameters;

    /// Builds the search state (trees, time window, goal roots) for a
    /// problem whose start and goal passed the loop's precheck.
    fn init(params: &Self::Params, ctx: &mut PlanningContext<'_>, rng: &mut ChaCha8Rng) -> Result<Self, Refusal>;

    /// One iteration while no solution exists.
    fn search(&mut self, ctx: &mut PlanningContext<'_>, rng: &mut ChaCha8Rng) -> Flow;

    /// One iteration of the anytime phase, once a solution exists; the
    /// default searches on. The loop calls it only when the termination
    /// does not stop at the first solution.
    fn improve(&mut self, ctx: &mut PlanningContext<'_>, rng: &mut ChaCha8Rng) -> Flow {
        self.search(ctx, rng)
    }

    /// The number of nodes in the forward and the reverse tree(s), for the
    /// counters at the end of the run.
    fn tree_sizes(&self) -> (usize, usize) {
        (0, 0)
    }
}

/// The [`Planner`] made of a strategy `S` and its parameters.
pub struct StrategyPlanner<S: Strategy> {
    params: S::Params,
    strategy: PhantomData<fn() -> S>,
}

impl<S: Strategy> StrategyPlanner<S> {
    /// The planner with `params`, each checked against its declared range.
    pub fn new(params: S::Params) -> Result<Self, ParamError> {
        params::validate(&params)?;
        Ok(Self { params, strategy: PhantomData })
    }

    /// The typed parameters.
    pub fn typed_params(&self) -> &S::Params {
        &self.params
    }

    /// Plans like [`Planner::solve`] and also returns the strategy's final
    /// state (`None` when the problem was refused before searching).
    pub fn run(&self, problem: &Problem<'_>, termination: &Termination, rng: &mut ChaCha8Rng) -> (Outcome, Option<S>) {
        let mut ctx = PlanningContext::new(problem, termination);
        if let Some(refusal) = ctx.precheck() {
            return (ctx.refuse(refusal), None);
        }
        let mut strategy = match S::init(&self.params, &mut ctx, rng) {
            Ok(s) => s,
            Err(refusal) => return (ctx.refuse(refusal), None),
        };
        while !ctx.should_stop() {
            ctx.begin_iteration();
            let flow = match ctx.solutions().is_empty() {
                true => strategy.search(&mut ctx, rng),
                false => strategy.improve(&mut ctx, rng),
            };
            if flow == Flow::Done {
                break;
            }
        }
        let (forward, reverse) = strategy.tree_sizes();
        (ctx.finish(forward, reverse), Some(strategy))
    }
}

impl<S: Strategy> Default for StrategyPlanner<S> {
    fn default() -> Self {
        Self { params: S::Params::default(), strategy: PhantomData }
    }
}

impl<S: Strategy> Clone for StrategyPlanner<S> {
    fn clone(&self) -> Self {
        Self { params: self.params, strategy: PhantomData }
    }
}

impl<S: Strategy> std::fmt::Debug for StrategyPlanner<S> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StrategyPlanner").field("name", &S::NAME).field("params", &self.params).finish()
    }
}

impl<S: Strategy> Planner for StrategyPlanner<S> {
    fn name(&self) -> &'static str {
        S::NAME
    }

    fn params(&self) -> ParamValues {
        ParamValues::of(S::NAME, &self.params)
    }

    fn set_param(&mut self, name: &str, value: f64) -> Result<(), ParamError> {
        params::set_by_name(S::NAME, &mut self.params, name, value)
    }

    fn solve(&self, problem: &Problem<'_>, termination: &Termination, rng: &mut ChaCha8Rng) -> Outcome {
        self.run(problem, termination, rng).0
    }
}
