"""Multi-core batch stepping: the batch split into contiguous chunks, one per thread.

Each chunk runs the serial ``batch_step`` of its kernel on views of the batched
arrays, with its own row of the work buffers (wbuf, ibuf: one row per chunk), so every
copy's arithmetic is the serial one and results are bit-identical to ``batch_step`` on
the whole batch.
"""
from numba import njit, prange

from . import _planar, _rod3d


@njit(parallel=True, cache=True)
def planar_chunks(nchunks, Q, e, h, g, hs, sr, cq, cqh, pHc, Tc, Fc, t, pHb, Ts, dt, Fn,
                  act, n_el, Le, iu, pt_off, pt_u, pt_y0, pt_ws, pt_wg, pt_cell, sh_off,
                  sh_cell, sh_As, sh_Ag, sh_Jw, sh_Jg, pt_cc, cell_zone, cell_tau, gp, P, Pu, lnJ, sp, pE,
                  ptau, opts, conv, iters, nsub, wbuf, ibuf):
    B = Q.shape[0]
    for c in prange(nchunks):
        a = c * B // nchunks
        b = (c + 1) * B // nchunks
        _planar.batch_step(Q[a:b], e[a:b], h[a:b], g[a:b], hs[a:b], sr[a:b], cq[a:b],
                           cqh[a:b], pHc[a:b], Tc[a:b], Fc[a:b], t[a:b], pHb[a:b], Ts[a:b],
                           dt[a:b], Fn[a:b], act[a:b], n_el, Le, iu, pt_off, pt_u, pt_y0,
                           pt_ws, pt_wg, pt_cell, sh_off, sh_cell, sh_As, sh_Ag, sh_Jw,
                           sh_Jg, pt_cc, cell_zone,
                           cell_tau, gp, P, Pu, lnJ, sp, pE, ptau, opts, conv[a:b],
                           iters[a:b], nsub[a:b], wbuf[c], ibuf[c])


@njit(parallel=True, cache=True)
def rod3d_chunks(nchunks, X, q, fc, e, h, g, hs, sr, cq, cqh, pHc, Tc, Fc, t, pHb, Ts, dt,
                 Fn, act, n_el, Le, pt_off, pt_x, pt_y, pt_ws, pt_wg, pt_cell, sh_off,
                 sh_cell, sh_As, sh_Ag, sh_Jw, sh_Jg, pt_cc, cell_zone, cell_tau, gp, P, Pu, lnJ, sp, pE, ptau, opts,
                 rod_rot, okind, orad, oc, oa, conv, iters, nsub, wbuf, ibuf):
    B = X.shape[0]
    for c in prange(nchunks):
        a = c * B // nchunks
        b = (c + 1) * B // nchunks
        _rod3d.batch_step(X[a:b], q[a:b], fc[a:b], e[a:b], h[a:b], g[a:b], hs[a:b], sr[a:b],
                          cq[a:b], cqh[a:b], pHc[a:b], Tc[a:b], Fc[a:b], t[a:b], pHb[a:b],
                          Ts[a:b], dt[a:b], Fn[a:b], act[a:b], n_el, Le, pt_off, pt_x, pt_y,
                          pt_ws, pt_wg, pt_cell, sh_off, sh_cell, sh_As, sh_Ag, sh_Jw, sh_Jg,
                          pt_cc, cell_zone,
                          cell_tau, gp, P, Pu, lnJ, sp, pE, ptau, opts, rod_rot, okind, orad,
                          oc, oa, conv[a:b], iters[a:b], nsub[a:b], wbuf[c], ibuf[c])
