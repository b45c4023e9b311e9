"""Peer QP solvers on the project's dumped QPs (docs/qp-dump.md), cold and warm-started, timed and checked.

    python tools/qp/peers.py --from DIR/qp.dump --json OUT.json [--limit N]

Run by `cargo xtask bench qp --from DIR --peers` (which installs tools/qp/requirements.txt into
target/qp-peers-venv); the same records the Rust side solves, in tick order, per stage.

Each solver is called through its own Python API, not through qpsolvers' `solve_problem`, so that the timing
holds no conversion: every matrix is converted to the solver's form (dense Fortran order, CSC, stacked
one-sided rows) before the clock starts. The time is `time.perf_counter_ns()` around the calls that take the
problem's values and return the answer: those that factorise and iterate (setup + solve where the API splits
them, since the project's solve includes its factorisation too); an object constructed from sizes only is made
outside. The solver's own reported time is given beside it where it has one.

Forms:
- cold: nothing kept between QPs.
- warm: DAQP gets the previous QP's multipliers (`dual_start`: its initial working set from their signs);
  ProxQP one `dense.QP` per stage, `update` then `solve` with WARM_START_WITH_PREVIOUS_RESULT; OSQP one solver
  per stage, `update` of the values (when the sparsity pattern is unchanged, else a new `setup` plus
  `warm_start` with the previous x, y) then `solve`, warm starting on; PIQP one solver per stage, `update` then
  `solve` (it keeps its setup; an interior-point method has no warm start of its iterates).
- quadprog and Clarabel: cold only (no warm start in their APIs).

Accuracy, on the QPs the project solved: contact point forces against the dump's solution (N, the dump's
force maps), the primal residual, and the stationarity residual and complementarity in the dump's sign
convention for the solvers whose multipliers map onto it (DAQP, ProxQP, OSQP; the others: NaN).
"""

import argparse
import json
import sys
import time
from importlib import metadata
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import qpdump  # noqa: E402

BIG = 1e20  # stands for an infinite side where a solver wants finite numbers


def versions():
    out = {}
    for p in ["daqp", "proxsuite", "quadprog", "osqp", "piqp", "clarabel", "numpy", "scipy"]:
        try:
            out[p] = metadata.version(p)
        except metadata.PackageNotFoundError:
            pass
    return out


class Qp:
    """One dumped QP, with the forms the solvers take (built before any timing)."""

    def __init__(self, r):
        self.r = r
        self.H, self.g = r["H"], r["g"]
        self.Aeq, self.beq = r["A_eq"], r["b_eq"]
        # Rows with both sides infinite (the rows of inactive contacts) are no constraint: left out for every
        # peer (PIQP asks for it; the project's backends get them and skip them themselves).
        keep = np.isfinite(r["l"]) | np.isfinite(r["u"])
        self.C, self.l, self.u = r["C"][keep], r["l"][keep], r["u"][keep]
        self.lb, self.ub = r["lb"], r["ub"]
        self.n = r["n"]
        self.Hf = np.asfortranarray(self.H)

    def primal(self, x):
        v = 0.0
        if len(self.beq):
            v = max(v, np.max(np.abs(self.Aeq @ x - self.beq)))
        if len(self.l):
            cx = self.C @ x
            v = max(v, np.max(self.l - cx), np.max(cx - self.u))
        return max(v, np.max(self.lb - x), np.max(x - self.ub), 0.0)

    def dual(self, x, y, z, w):
        s = self.H @ x + self.g + self.Aeq.T @ y + self.C.T @ z + w
        return float(np.max(np.abs(s)))

    def compl(self, x, z, w):
        @np.errstate(invalid="ignore")
        def side(m, v, lo, hi):
            free = lo == hi
            up = np.where(np.isfinite(hi), m * np.abs(hi - v), m)
            dn = np.where(np.isfinite(lo), -m * np.abs(v - lo), -m)
            c = np.where(m > 0, up, np.where(m < 0, dn, 0.0))
            c[free] = 0.0
            return float(np.max(c)) if len(c) else 0.0
        return max(side(z, self.C @ x, self.l, self.u), side(w, x, self.lb, self.ub))

    def force_err(self, x):
        ref = self.r["x"]
        worst = 0.0
        for c in self.r["contacts"]:
            d = qpdump.point_forces(c, x) - qpdump.point_forces(c, ref)
            if len(d):
                worst = max(worst, float(np.max(np.linalg.norm(d, axis=1))))
        return worst


# ---------------------------------------------------------------------------------------------------- DAQP

class Daqp:
    name = "daqp"
    forms = ("cold", "warm")

    def __init__(self):
        import daqp
        self.daqp = daqp
        self.prev = {}

    def prepare(self, q):
        A = np.vstack([q.Aeq, q.C])
        bu = np.concatenate([q.ub, q.beq, q.u])
        bl = np.concatenate([q.lb, q.beq, q.l])
        sense = np.where(bu == bl, 5, 0).astype(np.int32)
        return (q.Hf, q.g.copy(), np.ascontiguousarray(A), np.clip(bu, -1e30, 1e30),
                np.clip(bl, -1e30, 1e30), sense)

    def solve(self, q, data, form, stage):
        H, f, A, bu, bl, sense = data
        kw = {}
        if form == "warm" and stage in self.prev and len(self.prev[stage]) == len(bu):
            kw["dual_start"] = self.prev[stage]
        t = time.perf_counter_ns()
        x, fval, flag, info = self.daqp.solve(H, f, A, bu, bl, sense.copy(), **kw)
        dt = time.perf_counter_ns() - t
        ok = flag == 1
        lam = np.asarray(info.get("lam", np.zeros(len(bu))))
        if form == "warm":
            self.prev[stage] = lam if ok else None
            if not ok:
                del self.prev[stage]
        n, meq = q.n, len(q.beq)
        duals = (lam[n:n + meq], lam[n + meq:], lam[:n]) if ok else None
        internal = (info.get("solve_time", np.nan) + info.get("setup_time", 0.0)) * 1e6
        return ok, np.asarray(x), duals, dt / 1e3, internal


# -------------------------------------------------------------------------------------------------- ProxQP

class ProxQp:
    name = "proxqp"
    forms = ("cold", "warm")

    def __init__(self):
        from proxsuite import proxqp
        self.proxqp = proxqp
        self.warm = {}

    def prepare(self, q):
        fin = lambda v: np.clip(v, -BIG, BIG)  # noqa: E731
        return (q.Hf, q.g, np.asfortranarray(q.Aeq), q.beq, np.asfortranarray(q.C), fin(q.l), fin(q.u),
                fin(q.lb), fin(q.ub))

    def _new(self, q):
        s = self.proxqp.dense.QP(q.n, len(q.beq), len(q.l), True)
        s.settings.eps_abs = 1e-8
        s.settings.eps_rel = 0.0
        s.settings.verbose = False
        s.settings.compute_timings = True
        return s

    def solve(self, q, data, form, stage):
        if form == "cold":
            s = self._new(q)
            s.settings.initial_guess = self.proxqp.InitialGuess.NO_INITIAL_GUESS
            t = time.perf_counter_ns()
            s.init(*data)
            s.solve()
            dt = time.perf_counter_ns() - t
        else:
            s = self.warm.get(stage)
            # The sizes change when a contact switches (its rows' sides become finite): a new solver then.
            if s is None or (s.model.dim, s.model.n_eq, s.model.n_in) != (q.n, len(q.beq), len(q.l)):
                s = self._new(q)
                self.warm[stage] = s
                t = time.perf_counter_ns()
                s.init(*data)
                s.solve()
                dt = time.perf_counter_ns() - t
            else:
                s.settings.initial_guess = self.proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
                t = time.perf_counter_ns()
                s.update(*data)
                s.solve()
                dt = time.perf_counter_ns() - t
        res = s.results
        ok = res.info.status == self.proxqp.PROXQP_SOLVED
        x = np.array(res.x)
        z = np.array(res.z)
        m_in = len(q.l)
        duals = (np.array(res.y), z[:m_in], z[m_in:]) if ok else None
        internal = res.info.setup_time + res.info.solve_time  # µs
        return ok, x, duals, dt / 1e3, internal


# ---------------------------------------------------------------------------------------------------- OSQP

class Osqp:
    name = "osqp"
    forms = ("cold", "warm")

    def __init__(self):
        import osqp
        from scipy import sparse
        self.osqp, self.sparse = osqp, sparse
        self.warm = {}
        self.settings = dict(verbose=False, eps_abs=1e-7, eps_rel=1e-7, polishing=True, max_iter=20000)

    def prepare(self, q):
        sp = self.sparse
        P = sp.csc_matrix(np.triu(q.H))
        A = sp.csc_matrix(np.vstack([q.Aeq, q.C, np.eye(q.n)]))
        lo = np.concatenate([q.beq, q.l, q.lb])
        hi = np.concatenate([q.beq, q.u, q.ub])
        return P, A, lo, hi

    def _setup(self, q, data):
        P, A, lo, hi = data
        s = self.osqp.OSQP()
        return s, (lambda: s.setup(P=P, q=q.g, A=A, l=lo, u=hi, **self.settings))

    def solve(self, q, data, form, stage):
        P, A, lo, hi = data
        if form == "cold":
            s, setup = self._setup(q, data)
            t = time.perf_counter_ns()
            setup()
            res = s.solve()
            dt = time.perf_counter_ns() - t
        else:
            prev = self.warm.get(stage)
            same = (prev is not None and np.array_equal(prev[1].indices, P.indices)
                    and np.array_equal(prev[1].indptr, P.indptr) and np.array_equal(prev[2].indices, A.indices)
                    and np.array_equal(prev[2].indptr, A.indptr))
            if same:
                s = prev[0]
                t = time.perf_counter_ns()
                s.update(Px=P.data, Ax=A.data, q=q.g, l=lo, u=hi)
                res = s.solve()
                dt = time.perf_counter_ns() - t
            else:
                s, setup = self._setup(q, data)
                t = time.perf_counter_ns()
                setup()
                if prev is not None and prev[3] is not None and len(prev[3][0]) == q.n \
                        and len(prev[3][1]) == len(lo):
                    s.warm_start(x=prev[3][0], y=prev[3][1])
                res = s.solve()
                dt = time.perf_counter_ns() - t
            self.warm[stage] = (s, P, A, (res.x, res.y) if res.x is not None else None)
        ok = res.info.status_val in (1,)  # OSQP_SOLVED
        x = np.array(res.x) if res.x is not None else np.full(q.n, np.nan)
        meq, m_in = len(q.beq), len(q.l)
        y = np.array(res.y) if res.y is not None else None
        duals = (y[:meq], y[meq:meq + m_in], y[meq + m_in:]) if ok and y is not None else None
        internal = (res.info.setup_time + res.info.solve_time + res.info.polish_time) * 1e6 \
            if form == "cold" or not same else (res.info.update_time + res.info.solve_time
                                                + res.info.polish_time) * 1e6
        return ok, x, duals, dt / 1e3, internal


# ---------------------------------------------------------------------------------------------------- PIQP

class Piqp:
    name = "piqp"
    forms = ("cold", "warm")

    def __init__(self):
        import piqp
        self.piqp = piqp
        self.warm = {}

    def prepare(self, q):
        # PIQP takes infinite sides as they are (large finite ones make its interior point stall).
        return (q.Hf, q.g, np.asfortranarray(q.Aeq), q.beq, np.asfortranarray(q.C), q.l, q.u, q.lb, q.ub)

    def _new(self):
        s = self.piqp.DenseSolver()
        s.settings.verbose = False
        s.settings.eps_abs = 1e-8
        s.settings.eps_rel = 1e-9
        s.settings.compute_timings = True
        return s

    def solve(self, q, data, form, stage):
        dims = (q.n, len(q.beq), len(q.l))
        s, was = self.warm.get(stage, (None, None)) if form == "warm" else (None, None)
        if s is None or was != dims:
            s = self._new()
            t = time.perf_counter_ns()
            s.setup(*data)
            status = s.solve()
            dt = time.perf_counter_ns() - t
            if form == "warm":
                self.warm[stage] = (s, dims)
        else:
            t = time.perf_counter_ns()
            s.update(*data)
            status = s.solve()
            dt = time.perf_counter_ns() - t
        ok = status == self.piqp.PIQP_SOLVED
        x = np.array(s.result.x)
        internal = s.result.info.run_time * 1e6
        return ok, x, None, dt / 1e3, internal


# ------------------------------------------------------------------------------------------------ quadprog

class Quadprog:
    name = "quadprog"
    forms = ("cold",)

    def __init__(self):
        import quadprog
        self.qp = quadprog

    def prepare(self, q):
        # quadprog: min ½ xᵀ G x − aᵀ x  s.t.  Cᵀ x ≥ b, the first meq with equality.
        eqr = [q.Aeq]
        eqb = [q.beq]
        ineq = []
        ineqb = []
        e = q.l == q.u
        eqr.append(q.C[e])
        eqb.append(q.l[e])
        for M, lo, hi in ((q.C[~e], q.l[~e], q.u[~e]), (np.eye(q.n), q.lb, q.ub)):
            fe = lo == hi
            eqr.append(M[fe])
            eqb.append(lo[fe])
            lo_ok = np.isfinite(lo) & ~fe
            hi_ok = np.isfinite(hi) & ~fe
            ineq += [M[lo_ok], -M[hi_ok]]
            ineqb += [lo[lo_ok], -hi[hi_ok]]
        Ceq = np.vstack(eqr)
        Cm = np.vstack([Ceq] + ineq)
        b = np.concatenate(eqb + ineqb)
        return np.array(q.H), -q.g, np.ascontiguousarray(Cm.T), b, Ceq.shape[0]

    def solve(self, q, data, form, stage):
        G, a, Ct, b, meq = data
        t = time.perf_counter_ns()
        try:
            x = self.qp.solve_qp(G, a, Ct, b, meq)[0]
            ok = True
        except ValueError:
            x, ok = np.full(q.n, np.nan), False
        dt = time.perf_counter_ns() - t
        return ok, np.asarray(x), None, dt / 1e3, np.nan


# ------------------------------------------------------------------------------------------------ Clarabel

class Clarabel:
    name = "clarabel-py"
    forms = ("cold",)

    def __init__(self):
        import clarabel
        from scipy import sparse
        self.cl, self.sparse = clarabel, sparse

    def prepare(self, q):
        sp = self.sparse
        eye = np.eye(q.n)
        e = q.l == q.u
        fe = q.lb == q.ub
        zero_rows = [q.Aeq, q.C[e], eye[fe]]
        zero_b = [q.beq, q.u[e], q.ub[fe]]
        nn_rows, nn_b = [], []
        for M, lo, hi in ((q.C[~e], q.l[~e], q.u[~e]), (eye[~fe], q.lb[~fe], q.ub[~fe])):
            hi_ok, lo_ok = np.isfinite(hi), np.isfinite(lo)
            nn_rows += [M[hi_ok], -M[lo_ok]]
            nn_b += [hi[hi_ok], -lo[lo_ok]]
        Z = np.vstack(zero_rows)
        N = np.vstack(nn_rows)
        A = sp.csc_matrix(np.vstack([Z, N]))
        b = np.concatenate(zero_b + nn_b)
        cones = [self.cl.ZeroConeT(Z.shape[0]), self.cl.NonnegativeConeT(N.shape[0])]
        s = self.cl.DefaultSettings()
        s.verbose = False
        return sp.csc_matrix(np.triu(q.H)), q.g, A, b, cones, s

    def solve(self, q, data, form, stage):
        P, g, A, b, cones, s = data
        t = time.perf_counter_ns()
        solver = self.cl.DefaultSolver(P, g, A, b, cones, s)
        sol = solver.solve()
        dt = time.perf_counter_ns() - t
        ok = str(sol.status) in ("Solved", "SolverStatus.Solved")
        return ok, np.array(sol.x), None, dt / 1e3, sol.solve_time * 1e6


def make_solvers():
    """The peers that import; the others with why."""
    out, missing = [], {}
    for cls in (Daqp, ProxQp, Quadprog, Osqp, Piqp, Clarabel):
        try:
            out.append(cls())
        except ImportError as e:
            missing[cls.name] = str(e)
    return out, missing


def pct(v, q):
    if not v:
        return float("nan")
    s = sorted(v)
    k = min(len(s), max(1, int(np.ceil(q * len(s))))) - 1
    return s[k]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--from", dest="src", required=True, help="the dump file (DIR/qp.dump)")
    ap.add_argument("--json", required=True)
    ap.add_argument("--limit", type=int, default=None)
    ap.add_argument("--skip", type=int, default=0, help="records to pass over before the first solved")
    args = ap.parse_args()
    solvers, missing = make_solvers()
    acc = {}
    meta, records = qpdump.iter_records(args.src)
    count = 0
    seen = 0
    for r in records:
        seen += 1
        if seen <= args.skip:
            continue
        if args.limit is not None and count >= args.limit:
            break
        count += 1
        if r["m_soc"] > 0:
            continue  # cone rows: none of these peers is given them here
        q = Qp(r)
        certified = r["status"] in ("solved", "almost_solved")
        for s in solvers:
            data = s.prepare(q)
            for form in s.forms:
                key = (r["stage"], s.name, form)
                a = acc.setdefault(key, dict(n=0, times=[], internal=[], failed=0, force=0.0, primal=0.0,
                                             dual=float("nan"), compl=float("nan")))
                a["n"] += 1
                try:
                    ok, x, duals, us, internal = s.solve(q, data, form, r["stage"])
                except Exception as e:  # a solver's own exception is a failed solve, counted
                    print(f"{s.name} {form} tick {r['tick']}: {e}", file=sys.stderr)
                    ok, x, duals, us, internal = False, None, None, float("nan"), float("nan")
                if not ok or x is None or not np.all(np.isfinite(x)):
                    a["failed"] += 1
                    continue
                # Times of the solved QPs only; the failures are counted.
                a["times"].append(us)
                if not np.isnan(internal):
                    a["internal"].append(internal)
                if certified:
                    a["force"] = max(a["force"], q.force_err(x))
                    a["primal"] = max(a["primal"], q.primal(x))
                    if duals is not None:
                        y, z, w = duals
                        d, c = q.dual(x, y, z, w), q.compl(x, z, w)
                        a["dual"] = d if np.isnan(a["dual"]) else max(a["dual"], d)
                        a["compl"] = c if np.isnan(a["compl"]) else max(a["compl"], c)
        if count % 200 == 0:
            print(f"peers: {count} QPs", file=sys.stderr)
    rows = []
    for (stage, name, form), a in acc.items():
        rows.append(dict(stage=stage, solver=name, form=form, n=a["n"], solved=a["n"] - a["failed"],
                         median_us=pct(a["times"], 0.5), p99_us=pct(a["times"], 0.99),
                         max_us=max(a["times"]) if a["times"] else float("nan"),
                         internal_median_us=pct(a["internal"], 0.5), force_err_n=a["force"], primal=a["primal"],
                         dual=a["dual"], compl=a["compl"]))
    out = dict(versions=versions(), missing=missing, qps=count, rows=rows,
               timing="time.perf_counter_ns() around the solver's own calls, data converted before")
    for row in rows:
        for k, v in row.items():
            if isinstance(v, float) and not np.isfinite(v):
                row[k] = None  # JSON has no NaN
    Path(args.json).write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
