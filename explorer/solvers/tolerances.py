"""Every tolerance and iteration cap of the tension solvers, with what it bounds and why.

Relative tolerances are fractions of the pose's own scale: ``|W|`` (the largest entry of the
wrench the cables must supply, N or N m), a cable's ``T_max``, or the chord tensions ``x``.
"""

# -- what an answer must meet -------------------------------------------------------------
#: The promise of an ``ok`` pose: the equilibrium residual recomputed from the cables' pulls
#: is at most this fraction of ``|W|`` (1e-9 m g for a point mass).
RESIDUAL_LIMIT = 1e-9
#: Converged Newton iterate: equilibrium residual at most ``EQ_TOL |W|``, ten times inside the
#: promise so that the independent recomputation (other rounding) still meets it.
EQ_TOL = 1e-10
#: An ``ok`` answer's residual, as the kernel measures it, may be at most this multiple of
#: ``EQ_TOL |W|`` (the barrier and the bracket end within round-off of EQ_TOL).
FINAL_RESIDUAL_FACTOR = 10.0
#: A bound is met when violated by less than ``BOUND_TOL T_max`` [N] (round-off of the
#: catenary's tensions, ~1e-13 relative, far inside).
BOUND_TOL = 1e-9
#: Lexicographic min-max: the second stage (min-variance) keeps every cable's largest tension
#: within this fraction of the first stage's optimum t* (so the largest tension is t* to
#: 1e-8, and the distribution is unique and continuous along a smooth path).
LEXICOGRAPHIC_TOL = 1e-8
#: A first-stage min-max answer whose cables number m - n + 1 at t* or at T_min, within this
#: fraction, is a vertex of the feasible set: unique, so the second stage is skipped there.
UNIQUE_TOL = 1e-7

# -- Newton on the KKT conditions ---------------------------------------------------------
#: Default per-pose iteration cap of ``newton-kkt`` (free and active-set Newton; typically 2
#: steps from the hefty-cable start on the camera robot).
NEWTON_ITERATIONS = 50
#: A Newton step below this fraction of ``max |x|`` ends the iteration once the residual is
#: checked: Newton's quadratic rate leaves an error of the order of its square (1e-10).
ACCEPT_STEP = 1e-5
#: An active bound is released when its multiplier has the wrong sign by more than
#: ``RELEASE_TOL (1 + |grad|)``: round-off of the multiplier estimate, not a real sign.
RELEASE_TOL = 1e-9

# -- barrier (interior point) on the objective --------------------------------------------
#: Iteration cap of the barrier method, as a multiple of the Newton cap (it takes ~10 Newton
#: steps per decade of mu over 7 decades).
BARRIER_FACTOR = 20
#: First and last barrier weights, relative to ``(|W| / m)^2`` (the objective's scale). The
#: polish that follows makes the answer exact; a lower floor would put the barrier's optimum
#: closer to a bound than one ulp of it.
BARRIER_MU_START = 1e-2
BARRIER_MU_FLOOR = 1e-9
#: The barrier's answer within this fraction of its box width of a bound: that bound is
#: taken as active by the active-set polish.
POLISH_GAP = 1e-6
#: Step halvings of a line search before it gives up (2^-40: below round-off).
LINE_SEARCH_HALVINGS = 40
#: An infeasible barrier or phase one stops when its best residual has not halved within
#: this many iterations.
STAGNATION_WINDOW = 200

# -- phase one (least residual of equilibrium in the box) ---------------------------------
#: Iteration cap of phase one, as a multiple of the Newton cap.
PHASE_ONE_FACTOR = 40
#: Phase one stops at a residual below this fraction of ``|W|`` and hands over to the exact
#: Newton projection; above it at the end, the pose is not feasible by phase one.
PHASE_ONE_HANDOVER = 1e-3
#: Its barrier weight falls to this fraction of ``|W|^2 / m`` (near-zero residuals resolved).
PHASE_ONE_MU_FLOOR = 1e-14
#: Newton projection steps on the equations alone after phase one.
PROJECTION_ITERATIONS = 30

# -- min-max ------------------------------------------------------------------------------
#: Relative width of the bracket on the largest tension when the bracket fallback runs.
MINMAX_RTOL = 1e-6
#: Steps of that bracket.
MINMAX_BRACKET_STEPS = 200
#: Barrier weights of the epigraph method, relative to the largest tension over m: the
#: answer is within ``3 m mu`` of a KKT point (about 3e-10 relative at the floor).
EPIGRAPH_MU_START = 1e-3
EPIGRAPH_MU_FLOOR = 1e-11
#: Step halvings of the epigraph's line search.
EPIGRAPH_HALVINGS = 50
#: The epigraph's Newton step by the Schur complement of its diagonal block D only where
#: min(D) > this x max(D); a wider spread is solved in full. On random systems of its form
#: the elimination's normwise backward error is ~1e-12 up to this spread (at worst 4e-11
#: in tests/test_schur.py's 300; numpy's LU 1e-16), and reached 2e-10 at 12 decades. A
#: Newton step needs only a relative error well below one: the line search and the stop on
#: the true residual decide.
EPIGRAPH_SCHUR_SPREAD = 1e-8
#: The epigraph's answer t* is checked by one bracket step at ``t* (1 - MINMAX_CHECK)``: the
#: problem is not convex, and the barrier can stop at a KKT point above the least largest
#: tension (on 5- and 6-cable point-mass robots, 10 of 2,466 ok poses, up to 54 % above;
#: docs/physics.md §5). Where that step finds a distribution, the bracket goes on from it,
#: so an answer more than this fraction above the least is not returned unless phase one
#: misses a distribution that exists there.
MINMAX_CHECK = 1e-3

# -- per-cable intervals and certificates -------------------------------------------------
#: Regula falsi (Illinois) steps for an interval end; the bracket on log x closes to 1e-14.
INTERVAL_ITERATIONS = 100
#: Golden-section steps for the smallest largest tension of one cable.
GOLDEN_ITERATIONS = 200
#: The certificates' 1-D maxima: regula falsi (Illinois) steps for a sign change of V''
#: (the bracket on log x closes to 1e-12 in about ten), and Newton steps, kept in a bisection
#: bracket, for the stationary point of a concave piece (to 1e-15 relative).
MAX_1D_INFLECTION = 80
MAX_1D_NEWTON = 200
#: The scan of V'' on log x for the convex piece of an elastic cable between two concave ends
#: (exit above the platform): its step, and at most this many points (a box of e^12.8 at that
#: step; wider boxes get a wider step). A piece narrower than the step can be missed; such
#: pieces exist only near the slope where the piece vanishes, and the bound's shortfall there
#: falls as the fourth power of the step (docs/physics.md §5 gives the measured sizes).
MAX_1D_SCAN_STEP = 0.02
MAX_1D_SCAN = 640
#: Compass-search steps refining the multipliers of the pairwise certificate.
COMPASS_STEPS = 80
#: Boxes the split certificate may test: where one pairwise certificate cannot prove a box
#: empty (weak duality sees only the convex hull of the cables' pulls, which near the edge of
#: the feasible set can hold the wrench although no equilibrium does), the box is bisected on
#: log x and each piece tested, at most this many in all (each up to ~0.5 ms). 3-13 boxes
#: proved the poses of the camera robot over its ground that one certificate left unproved.
SPLIT_BOXES = 32
#: A certificate proves infeasibility only by more than this fraction of its own size.
CERTIFICATE_TOL = 1e-9

# -- limits and clearance ----------------------------------------------------------------
#: A chord tension within this fraction of its bound counts as at the bound when a pose's
#: limit is named (the active-set polish ends exactly on its bounds; the barrier within
#: POLISH_GAP of the box width when the polish is not taken).
ACTIVE_TOL = 1e-7
#: min-max: the cables whose largest tension is within this fraction of the largest carry
#: the objective when the multipliers are estimated.
MAX_SET_TOL = 1e-6
#: An ``ok`` answer keeps every cable at least ``clearance - CLEARANCE_TOL`` [m] from the
#: floor and the obstacles: the clearance's lower bounds are found on the clearing side, so
#: this covers only the distance's own error: round-off (1e-9 m) and the box minimiser's stop
#: (at most 5e-7 m, physics.clearance), far inside the 1 mm promised.
CLEARANCE_TOL = 1e-6

# -- the paper's method (liu-qiu-2015) ----------------------------------------------------
#: Default iteration cap of the paper's fixed point.
FIXED_POINT_ITERATIONS = 200
#: Step 5's stop threshold is not given in the paper: stop when ``max |H_j - H_{j-1}|`` is
#: below this fraction of ``max H``.
FIXED_POINT_TOL = 1e-9
#: An iterate beyond this multiple of the weight carried has run away (diverged).
RUNAWAY = 1e6
