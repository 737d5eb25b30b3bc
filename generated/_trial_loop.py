"""A whole step, or a whole walk, in one compiled call: ``_walk_trial.c``.

Error-controlled integration with scipy's rules (``rtol``, ``atol``): Dormand-Prince 5(4), or
8(5,3) for tight tolerances. The input of every sample is computed in C (ZOH feedforward plus
a linear feedback about a sampled reference); events and falls are located on the method's
dense output to ``event_tol`` seconds; every reset of a multi-phase walker is applied; the
impacts' energies, the step length, the actuators' work (composite Simpson inside each step;
only when asked: ``work=False`` skips it, a fifth of a passive step's time, and reports NaN) and
the learning trial's missing sample come back with the step. :class:`TrialLoop` holds the
walker's description and every buffer, so a call costs one ``ctypes`` call and a few copies.

The C back end is needed: with CasADi's evaluator (no C compiler) construction raises
:class:`~generated.errors.InputError`.
"""

from __future__ import annotations

import ctypes

import numpy as np

from ._trial_setup import TrialSetup, _own
from ._trial_types import STATUS_REASON, WALK_EVENTS, TrialOutcome, WalkOutcome

__all__ = ["STATUS_REASON", "TrialLoop", "TrialOutcome", "WalkOutcome"]


class TrialLoop(TrialSetup):
    """The compiled step of one walker: a whole trial, a plain step, or a walk per call
    (the parameters are :class:`~generated._trial_setup.TrialSetup`'s)."""

    def walk(self, x0, n_steps, u_ff, ts, grounds=None, tau=None, work=True) -> WalkOutcome:
        """``n_steps`` steps in one compiled call, the same input every step.

        Parameters
        ----------
        x0 : ndarray, shape (n_x,)
            The first step's start (post-impact) state.
        n_steps : int
        u_ff : ndarray, shape (M, n_u)
            Every step's samples (the last held on).
        ts : float
            Their sample time (s).
        grounds : ndarray, shape (n_steps,), optional
            The foothold height of every step (m); default flat.
        tau : ndarray, shape (n_u,), optional
            An angular impulse at the start of every step (``velocity_impulse``).
        work : bool
            Integrate the actuators' work; without it ``positive_work`` and ``net_work`` are
            NaN (not measured) and the step is about a fifth faster. States, times and
            events do not depend on it, bit for bit.

        Returns
        -------
        WalkOutcome
        """
        model = self.model
        n = int(n_steps)
        with self._lock:
            slot = self._trial(u_ff, ts, None, None, 0.0, False)
            slot["trial"].measure_work = int(bool(work))
            np.copyto(slot["x0"], x0)
            out = self._walk_out(n)
            ground_ptr = tau_ptr = impulse = None
            if grounds is not None:
                np.copyto(out["grounds"], grounds)
                ground_ptr = out["grounds"].ctypes.data
            if tau is not None:
                np.copyto(out["tau"], tau)
                tau_ptr = out["tau"].ctypes.data
                if self._impulse is None:
                    self._impulse = _own(model.velocity_impulse._backend(), self._keep)
                impulse = ctypes.byref(self._impulse)
            rc = self._fn_many(
                self._walker_ref,
                slot["trial_ref"],
                n,
                ground_ptr,
                impulse,
                tau_ptr,
                *out["pointers"],
                WALK_EVENTS,
                ctypes.byref(out["n_done"]),
                ctypes.byref(out["n_evals"]),
                out["ev_energy"].ctypes.data,
                out["lengths"].ctypes.data,
            )
            if rc:
                raise RuntimeError(f"{model.name}: a generated function reported an error")
            return self._walk_outcome(slot, out, n)

    def _walk_outcome(self, slot: dict, out: dict, n: int) -> WalkOutcome:
        """The :class:`WalkOutcome` of a walk of ``n`` steps from its buffers (copied)."""
        tr = slot["trial"]
        done = int(out["n_done"].value)
        names = self.event_names
        counts = out["n_events"]
        events = [
            [
                (
                    names[out["ev_id"][k, e]],
                    float(out["ev_t"][k, e]),
                    out["ev_pre"][k, e].copy(),
                    out["ev_post"][k, e].copy(),
                    *out["ev_energy"][k, e].tolist(),
                )
                for e in range(counts[k])
            ]
            for k in range(done)
        ]
        fell = tr.status != 0
        return WalkOutcome(
            done,
            out["starts"][:done].copy(),
            out["pres"][:done].copy(),
            out["posts"][:done].copy(),
            out["times"][:done].copy(),
            out["work"][:done].copy(),
            out["net"][:done].copy(),
            events,
            int(tr.status),
            float(tr.fall_t) if fell else None,
            slot["fall"].copy() if fell else None,
            out["starts"][done].copy() if fell and done < n else None,
            int(out["n_evals"].value),
            out["lengths"][:done].copy(),
        )

    def step(self, x0, u_ff, ts, ground=0.0, work=True):
        """One step of a walk (no feedback, no missing sample), with the least overhead.

        Parameters
        ----------
        x0 : ndarray, shape (n_x,)
        u_ff : ndarray, shape (M, n_u)
            Feedforward samples; the last is held past ``M Ts``.
        ts : float
            The sample time (s).
        ground : float
            The next foothold's height (m).
        work : bool
            Integrate the actuators' work (else it is NaN), as in :meth:`walk`.

        Returns
        -------
        tuple
            ``(status, events, t_end, positive_work, net_work, step_length, fall_state)``:
            ``events`` as in :attr:`TrialOutcome.events`, ``t_end`` the heel strike's or
            the fall's time, ``fall_state`` ``None`` unless it fell.
        """
        with self._lock:
            last = self._last_step
            same = last is not None and last[0] is u_ff and last[1] == ts
            if same and last[2]["u_given"] is u_ff:
                b = last[2]  # the same read-only input, still in the slot (a passive walk)
                tr = b["trial"]
                tr.alpha, tr.missing = 0.0, 0
            else:
                b = self._trial(u_ff, ts, None, None, 0.0, False)
                tr = b["trial"]
                self._last_step = None if u_ff.flags.writeable else (u_ff, ts, b)
            np.copyto(b["x0"], x0)
            tr.ground, tr.h, tr.measure_work = ground, 0.0, int(bool(work))
            if self._fn(self._walker_ref, b["trial_ref"]):
                raise RuntimeError(f"{self.model.name}: a generated function reported an error")
            names, ids, times = self.event_names, b["eid"], b["et"]
            pre, post, energy = b["epre"], b["epost"], b["energy"]
            events = [
                (names[ids[i]], float(times[i]), pre[i].copy(), post[i].copy(), *energy[i].tolist())
                for i in range(tr.n_events_out)
            ]
            status = tr.status
            return (
                status,
                events,
                tr.fall_t if status else tr.t_end,
                tr.positive_work,
                tr.net_work,
                tr.step_length,
                b["fall"].copy() if status else None,
            )

    def run(self, x0, u_ff, ts, x_ref, gain=None, alpha=0.0, ground=0.0, work=True) -> TrialOutcome:
        """One step from ``x0``.

        Parameters
        ----------
        x0 : ndarray, shape (n_x,)
        u_ff : ndarray, shape (M, n_u)
            Feedforward samples; the last is held past ``M Ts``.
        ts : float
            The sample time (s).
        x_ref : ndarray, shape (M + 1, n_x)
            The feedback's target at the sample instants.
        gain : ndarray, shape (n_u, n_x) or (M, n_u, n_x), optional
            The feedback gain (one, or one per sample ``min(k, M - 1)``).
        alpha : float
            The feedback's scale: ``u = u_ff + alpha K_k (x*(min(k, M)) - x)``.
        ground : float
            The next foothold's height (m).
        work : bool
            Integrate the actuators' work (else it is NaN), as in :meth:`walk`.

        Returns
        -------
        TrialOutcome
        """
        model = self.model
        m = len(u_ff)
        with self._lock:
            b = self._trial(u_ff, ts, x_ref, gain, alpha, True)
            np.copyto(b["x0"], x0)
            tr = b["trial"]
            tr.ground, tr.measure_work = float(ground), int(bool(work))
            if self._fn(self._walker_ref, b["trial_ref"]):
                raise RuntimeError(f"{model.name}: a generated function reported an error")
            k = int(tr.k_started)
            n_ev = int(tr.n_events_out)
            events = [
                (
                    self.event_names[int(b["eid"][i])],
                    float(b["et"][i]),
                    b["epre"][i].copy(),
                    b["epost"][i].copy(),
                    *b["energy"][i].tolist(),
                )
                for i in range(n_ev)
            ]
            ok = tr.status == 0
            return TrialOutcome(
                int(tr.status),
                b["samples"][: int(tr.n_samples) if ok else min(k, m + 1)].copy(),
                b["u"][:k].copy(),
                b["phase"][:k].copy(),
                events,
                float(tr.t_end if ok else tr.fall_t),
                float(tr.fb_square),
                float(tr.positive_work),
                float(tr.net_work),
                None if ok else b["fall"].copy(),
                int(tr.n_evals),
                int(tr.n_accepted),
                int(tr.n_rejected),
                float(tr.step_length),
            )
