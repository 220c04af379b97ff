//! Naive Db-RRT, the paper's baseline that treats time as an afterthought:
//! bidirectional Db-RRT in the robot's state space, with the DDP repair of
//! the discontinuity-bounded path.
//!
//! Each iteration grows one tree (the start tree with probability
//! `p_forward`) towards a uniform state sample or, with probability
//! `goal_bias`, towards the other tree's root, with RAND; the other tree
//! then Connects towards the new node with BEST. Nearest neighbours use
//! `d_Q` alone and duplicates are pruned in state space (`d_Q < delta / 2`).
//! Forward nodes carry their time (primitive durations plus each jump's
//! lower-bound time, in whole steps) and are checked against the moving
//! obstacles at that time; reverse nodes have no known time and are checked
//! against the static obstacles only. When the trees meet within `delta`,
//! the whole path is time-stamped, its goal-tree part is checked against the
//! moving obstacles (a colliding connection is dropped) and the DDP repairs
//! it; the first checked solution ends the run (the baseline is not anytime).
//!
//! State-space duplicate pruning is what makes the method incomplete in
//! dynamic worlds (the paper's Remark 1): a state visited at the wrong time
//! blocks the same state at the right time. It is kept on purpose.

use dynoflux_collision::World;
use dynoflux_dynamics::random::unit;
use rand_chacha::ChaCha8Rng;

use crate::context::{PlanningContext, Refusal};
use crate::params::{CONNECT_STEPS, DDP_MAX_ITER, GOAL_BIAS, PROBABILITY, PrimitiveParams};
use crate::strategy::{Flow, Strategy};
use crate::toolbox::bidirectional::Bidirectional;
use crate::toolbox::expand::{PrimitiveExpansion, jump_steps};
use crate::toolbox::repair::{Guess, push_branch, repair};
use crate::toolbox::tree::{Edge, SpaceTimeMetric, TreePair};

crate::parameters! {
    /// The parameters of Naive Db-RRT.
    pub struct NaiveDbRrtParams {
        #[group]
        /// Primitive expansion of both trees; `delta` also bounds the gap where the trees meet.
        primitives: PrimitiveParams = PrimitiveParams::DEFAULT,
        /// Probability of growing the start tree in an iteration.
        p_forward: f64 = PROBABILITY.with_default(0.5),
        /// Probability of sampling the other tree's root.
        goal_bias: f64 = GOAL_BIAS,
        /// Most expansions of one Connect.
        connect_steps: usize = CONNECT_STEPS,
        /// DDP iterations per repair.
        ddp_max_iter: usize = DDP_MAX_ITER,
    }
}

/// The search state of Naive Db-RRT: a start tree and a goal tree in state
/// space.
pub struct NaiveDbRrt {
    params: NaiveDbRrtParams,
    search: Bidirectional,
}

impl Strategy for NaiveDbRrt {
    const NAME: &'static str = "naive-db-rrt";
    type Params = NaiveDbRrtParams;

    fn init(params: &NaiveDbRrtParams, ctx: &mut PlanningContext<'_>, _rng: &mut ChaCha8Rng) -> Result<Self, Refusal> {
        let (model, world) = (ctx.model(), ctx.world());
        let statics: Vec<_> = world.obstacles().iter().filter(|o| o.is_static()).cloned().collect();
        let static_world = World::new(world.min(), world.max(), statics).map_err(|_| Refusal::InvalidGoal)?;
        let mut trees = TreePair::new(SpaceTimeMetric::new(model, 0.0, false), model, ctx.start());
        let _ = trees.reverse.add(ctx.goal(), 0, None, Edge::Root);
        let expansion = PrimitiveExpansion::new(&params.primitives).with_reverse_world(static_world);
        let search = Bidirectional::new(trees, expansion, &params.primitives, params.connect_steps);
        Ok(Self { params: *params, search })
    }

    fn search(&mut self, ctx: &mut PlanningContext<'_>, rng: &mut ChaCha8Rng) -> Flow {
        let p = &self.params;
        let (model, world) = (ctx.model(), ctx.world());
        let (nx, dt) = (model.nx(), model.dt());
        let forward = unit(rng) < p.p_forward;
        let mut q = vec![0.0; nx];
        if unit(rng) < p.goal_bias {
            q.copy_from_slice(if forward { ctx.goal() } else { ctx.start() });
        } else {
            model.sample_state(rng, world.min(), world.max(), &mut q);
        }
        let Some((fi, ri)) = self.search.round(ctx, forward, (&q, 0), rng, |_, _, _| true) else {
            return Flow::Continue;
        };
        // Time-stamp the whole path: the goal-tree part starts after the
        // forward node's time plus the jump's lower-bound time.
        let (fwd, rev, library) = (&self.search.trees.forward, &self.search.trees.reverse, ctx.library());
        let mut guess = Guess::default();
        push_branch(model, library, fwd, fi, &mut guess);
        let k_a = guess.controls.len() / model.nu();
        let jump = jump_steps(model, fwd.q(fi), rev.q(ri)) as usize;
        guess.push_interpolated(model, fwd.q(fi), rev.q(ri), jump);
        push_branch(model, library, rev, ri, &mut guess);
        let tail = &guess.states[k_a * nx..];
        let hit = world.first_collision(model, tail, k_a as f64 * dt, dt);
        ctx.stats_mut().collision_checks += (tail.len() / nx) as u64;
        if hit.is_some() {
            return Flow::Continue;
        }
        match repair(ctx, &guess, p.ddp_max_iter).and_then(|controls| ctx.accept(&controls)) {
            // The naive baseline is not anytime: its first solution ends the search.
            Some(_) => Flow::Done,
            None => Flow::Continue,
        }
    }

    fn tree_sizes(&self) -> (usize, usize) {
        self.search.trees.sizes()
    }
}
