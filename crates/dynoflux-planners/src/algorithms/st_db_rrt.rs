//! ST-Db-RRT: bidirectional space-time Db-RRT with ST-RRT*'s conditional
//! sampling and goal-region expansion, RAND expansion, BEST connection, DDP
//! repair of the discontinuity-bounded path, and anytime improvement.
//!
//! One iteration: draw a conditional sample `(q, t)` in the time window;
//! Expand the current tree towards it with RAND (the trees alternate every
//! iteration); if a node was added, Connect the other tree towards it with
//! BEST; if the other tree then has a time-consistent node within `delta` of
//! it, assemble the path (start tree branch, the gap filled by
//! interpolation, goal tree branch), repair it with the DDP on the fixed
//! grid and offer it to the context. Goal roots (the goal state at grid
//! times in the window, free at that time) are added at the start, whenever
//! the window grows, and after each solution below its arrival time, so
//! that cheaper solutions can be found.
//!
//! Anytime phase: unless the run stops at its first solution, every new
//! solution is time-scaled at once (`repair::shorten`: the same path on a
//! 10 % shorter grid, repaired and checked, repeated while accepted; none
//! started after the time limit), and the search goes on in the window
//! closed at the best arrival time.
//!
//! The default batch `b` is 12 000 samples, ten times the paper's 1200: our
//! iterations are fast enough that with 1200 the window reached the horizon
//! long before the trees met, and the DDP could not repair the resulting
//! long guesses (docs/results.md). The window stops growing at `horizon`,
//! which also bounds the length of every guess handed to the DDP.

use rand_chacha::ChaCha8Rng;

use crate::context::{PlanningContext, Refusal};
use crate::params::{CONNECT_STEPS, DDP_MAX_ITER, ParamSpec, PrimitiveParams, SpaceTimeParams};
use crate::strategy::{Flow, Strategy};
use crate::toolbox::bidirectional::Bidirectional;
use crate::toolbox::expand::PrimitiveExpansion;
use crate::toolbox::repair::{assemble, repair, shorten};
use crate::toolbox::tree::{SpaceTimeMetric, TreePair};

crate::parameters! {
    /// The parameters of ST-Db-RRT (the paper's study, but for `batch`).
    pub struct StDbRrtParams {
        #[group]
        /// Primitive expansion of both trees; `delta` also bounds the gap where the trees meet.
        primitives: PrimitiveParams = PrimitiveParams::DEFAULT,
        #[group]
        /// Space-time sampling, with b = 12 000 samples per batch (10 times the paper's 1200; docs/results.md
        /// has the measurements).
        space_time: SpaceTimeParams = SpaceTimeParams { batch: 12000, ..SpaceTimeParams::DEFAULT },
        /// Most expansions of one Connect.
        connect_steps: usize = CONNECT_STEPS,
        /// DDP iterations per repair.
        ddp_max_iter: usize = DDP_MAX_ITER,
        /// Time-scaling repairs (10 % shorter each) after a new solution.
        shorten_rounds: usize = ParamSpec::new("repairs", 20.0, 0.0, 100.0),
    }
}

/// The search state of ST-Db-RRT: a start tree and a goal tree (goal roots
/// at several times) in space-time.
pub struct StDbRrt {
    params: StDbRrtParams,
    search: Bidirectional,
}

impl Strategy for StDbRrt {
    const NAME: &'static str = "st-db-rrt";
    type Params = StDbRrtParams;

    fn init(params: &StDbRrtParams, ctx: &mut PlanningContext<'_>, rng: &mut ChaCha8Rng) -> Result<Self, Refusal> {
        let model = ctx.model();
        let mut trees = TreePair::new(SpaceTimeMetric::new(model, params.space_time.lambda, true), model, ctx.start());
        ctx.open_window(&params.space_time, &mut trees.reverse, rng);
        let expansion = PrimitiveExpansion::new(&params.primitives);
        let search = Bidirectional::new(trees, expansion, &params.primitives, params.connect_steps);
        Ok(Self { params: *params, search })
    }

    fn search(&mut self, ctx: &mut PlanningContext<'_>, rng: &mut ChaCha8Rng) -> Flow {
        let p = &self.params;
        let Some((fi, ri)) = self.search.sampled_round(ctx, rng) else { return Flow::Continue };
        let trees = &self.search.trees;
        let guess = assemble(ctx.model(), ctx.library(), &trees.forward, fi, &trees.reverse, ri);
        let Some(first) = repair(ctx, &guess, p.ddp_max_iter).and_then(|controls| ctx.accept(&controls)) else {
            return Flow::Continue;
        };
        let mut found = vec![first];
        if ctx.anytime() {
            found.extend(shorten(ctx, p.ddp_max_iter, p.shorten_rounds));
        }
        for solution in found {
            // Goal roots that could improve on the new best arrival time.
            let (lower, _) = ctx.window_bounds();
            ctx.add_goal_roots(&mut self.search.trees.reverse, lower, solution.cost(), rng);
        }
        Flow::Continue
    }

    fn tree_sizes(&self) -> (usize, usize) {
        self.search.trees.sizes()
    }
}
