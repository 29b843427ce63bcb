"""Every energy's analytic gradient and Hessian against finite differences."""
from __future__ import annotations

import numpy as np
import pytest

from paper_ros.sheet.contact.barrier import log_barrier
from paper_ros.sheet.physics.assembly import NO_BLOCKS, assemble, coo_pattern, exact_hinge_hessians
from paper_ros.sheet.physics.bending import dihedral, dihedral_gradient, hinge_energy, hinge_gradient, hinge_hessian
from paper_ros.sheet.config import SheetConfig
from paper_ros.sheet.sheet import Sheet
from paper_ros.sheet.physics.stretching import rest_data, triangle_energy, triangle_gradient, triangle_hessian

RNG = np.random.default_rng(7)
MU, LAM = 1.5e4, 0.6e4


def _fd_grad(f, x, h):
    g = np.zeros_like(x)
    for i in np.ndindex(x.shape):
        xp, xm = x.copy(), x.copy()
        xp[i] += h
        xm[i] -= h
        g[i] = (f(xp) - f(xm)) / (2 * h)
    return g


def _fd_jac(f, x, h):
    """Columns d f / d x_i of a vector function of a flat x."""
    cols = []
    for i in range(x.size):
        xp, xm = x.copy(), x.copy()
        xp[i] += h
        xm[i] -= h
        cols.append((f(xp) - f(xm)) / (2 * h))
    return np.array(cols).T


def _rel(a, b):
    return np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300)


@pytest.mark.parametrize("stretch", [0.9, 1.0, 1.15])
def test_stretching_gradient_and_hessian(stretch):
    p = np.array([[0.0, 0.0], [0.012, 0.001], [0.004, 0.01]])
    G, A = rest_data(p[0], p[1], p[2])
    x = np.c_[p * stretch, np.zeros(3)] + 1e-3 * RNG.standard_normal((3, 3))
    g = triangle_gradient(x, G, A, MU, LAM)
    assert _rel(g, _fd_grad(lambda y: triangle_energy(y, G, A, MU, LAM), x, 1e-8)) < 1e-6
    H = triangle_hessian(x, G, A, MU, LAM, False)
    fdH = _fd_jac(lambda y: triangle_gradient(y.reshape(3, 3), G, A, MU, LAM).ravel(), x.ravel(), 1e-8)
    assert _rel(H, fdH) < 1e-6 and np.allclose(H, H.T)
    assert np.min(np.linalg.eigvalsh(triangle_hessian(x, G, A, MU, LAM, True))) > -1e-9 * np.max(np.abs(H))


def test_stretching_is_zero_and_flat_at_rest():
    p = np.array([[0.0, 0.0], [0.01, 0.0], [0.0, 0.01]])
    G, A = rest_data(p[0], p[1], p[2])
    R = np.linalg.qr(RNG.standard_normal((3, 3)))[0]
    x = np.c_[p, np.zeros(3)] @ R.T + 0.3  # rigid motion
    assert abs(triangle_energy(x, G, A, MU, LAM)) < 1e-18
    assert np.max(np.abs(triangle_gradient(x, G, A, MU, LAM))) < 1e-12


def test_rest_data_has_the_bits_of_the_lapack_inverse_it_replaced():
    """rest_data's closed-form D_m⁻¹ (and G = B D_m⁻¹) against the LAPACK inverse and
    matrix product it replaced, bit for bit (signs of zeros included), on random
    triangles, a third of them on a 1 cm grid (axis-aligned edges: zero entries); a
    singular D_m raises LinAlgError as np.linalg.inv did."""
    from numba import njit

    @njit
    def lapack(p0, p1, p2):
        Dm = np.empty((2, 2))
        Dm[:, 0] = p1 - p0
        Dm[:, 1] = p2 - p0
        B = np.array([[-1.0, -1.0], [1.0, 0.0], [0.0, 1.0]])
        return B @ np.linalg.inv(Dm), 0.5 * abs(Dm[0, 0] * Dm[1, 1] - Dm[0, 1] * Dm[1, 0])

    rng = np.random.default_rng(11)
    singular = 0
    for k in range(20000):
        P = rng.uniform(-0.1, 0.1, size=(3, 2)) * 10 ** rng.uniform(-3, 0)
        if k % 3 == 0:
            P = np.round(P, 2)
        try:
            want, area = lapack(P[0], P[1], P[2])
        except np.linalg.LinAlgError:
            singular += 1
            with pytest.raises(np.linalg.LinAlgError):
                rest_data(P[0], P[1], P[2])
            continue
        G, a = rest_data(P[0], P[1], P[2])
        assert np.array_equal(G, want) and np.array_equal(np.signbit(G), np.signbit(want)) and a == area, P
    assert singular > 100          # the grid's collinear triples were met


@pytest.mark.parametrize("fold", [0.0, 0.4, -1.2, 2.5])
def test_bending_gradient_and_exact_hessian(fold):
    c, s = np.cos(fold), np.sin(fold)
    x4 = np.array([[0, 0, 0], [0.01, 0, 0], [0.004, 0.009, 0], [0.006, -0.008 * c, -0.008 * s]], float)
    x4 = x4 + 2e-4 * RNG.standard_normal((4, 3))
    t, g = dihedral_gradient(*x4)
    assert _rel(g, _fd_grad(lambda y: dihedral(*y), x4, 1e-8)) < 1e-6
    k, rest = 2e-3, 0.3
    assert _rel(hinge_gradient(x4, k, rest), _fd_grad(lambda y: hinge_energy(y, k, rest), x4, 1e-8)) < 1e-6
    H = hinge_hessian(x4, k, rest, False)
    fdH = _fd_jac(lambda y: hinge_gradient(y.reshape(4, 3), k, rest).ravel(), x4.ravel(), 1e-8)
    assert _rel(H, fdH) < 1e-5 and np.allclose(H, H.T)


def test_a_wing_squashed_flat_has_a_bounded_bending_gradient():
    """A 3D triangle collapsed onto its hinge edge (area strain −100 %) made ∇θ ~ 1/height
    and the Newton matrix unfactorisable; under H_MIN of its pattern area the wing's
    normal is floored. A sound wing gives the same gradient, floor or not."""
    from paper_ros.sheet.physics.bending import H_MIN, dihedral_gradient_into, wing_floors
    P = np.array([[0, 0], [0.01, 0], [0.004, 0.009], [0.006, -0.008]], float)
    floors = wing_floors(P, np.array([[0, 1, 2, 3]], np.int64))[0]
    assert np.allclose(floors, (H_MIN * np.array([0.01 * 0.009, 0.01 * 0.008])) ** 2)
    sound = np.c_[P, [0.0, 0.0, 0.001, -0.002]]
    g0, g1 = np.zeros(12), np.zeros(12)
    assert dihedral_gradient_into(sound, g0) == dihedral_gradient_into(sound, g1, *floors)
    assert np.array_equal(g0, g1)
    squashed = sound.copy()
    squashed[2] = [0.004, 1e-13, 0.0]                 # c on the edge's line: the wing is a segment
    raw, capped = np.zeros(12), np.zeros(12)
    dihedral_gradient_into(squashed, raw)
    dihedral_gradient_into(squashed, capped, *floors)
    height_floor = H_MIN * 0.009                        # its pattern height, times H_MIN
    assert np.abs(raw).max() > 1e9
    assert np.all(np.isfinite(capped)) and np.abs(capped[6:9]).max() <= 1.0 / height_floor * (1 + 1e-9)


def _unfloored(solver, X):
    """The true bending gradient minus the floored one, with the solver's own arrays."""
    from paper_ros.sheet.physics.newton_loop import unfloored_bending_gradient
    mesh, phys, _, _, _, work = solver._kernel_args()
    return unfloored_bending_gradient(X, mesh, phys, work)


def test_the_solver_can_take_the_true_gradient_of_a_squashed_wing():
    """The floored gradient is not the energy's: crumple_tear's Newton found no decrease
    along it twice (a wing at 2 % of the floor) and rolled the frames back. The solver's
    correction (newton_loop.unfloored_bending_gradient) gives back the energy's own gradient;
    on sound wings it is zero."""
    from paper_ros.sheet.physics.bending import H_MIN
    sheet = Sheet.rectangle(0.05, 0.04, SheetConfig(rho_int=8000.0))
    solver, m = sheet.solver, sheet.mesh
    solver.held = np.zeros(len(m.P), np.bool_)
    rest = m.rest_angle.copy()
    m.rest_angle[:] = 0.1                                # bent at rest: the squashed wing's term pulls
    X = sheet.X + 1e-4 * RNG.standard_normal(sheet.X.shape)
    X[:, 2] += 0.01                                      # clear of the table
    assert not np.any(_unfloored(solver, X))      # sound wings: the floor changes nothing
    a, b, c, _ = m.hinges[len(m.hinges) // 2]
    e = m.P[b] - m.P[a]
    height = abs(e[0] * (m.P[c] - m.P[a])[1] - e[1] * (m.P[c] - m.P[a])[0]) / np.linalg.norm(e)
    across = np.cross(X[b] - X[a], [0.0, 0.0, 1.0])
    X[c] = X[a] + 0.37 * (X[b] - X[a]) + 0.2 * H_MIN * height * across / np.linalg.norm(across)   # 1/5 of the floor
    fix = _unfloored(solver, X)
    assert np.abs(fix).max() > 0.0

    def bending(Y):
        return assemble(Y, m.F, m.G, m.area, 0.0, 0.0, m.hinges, m.kh, m.rest_angle, m.wing, m.mass, 0.0, False,
                        0.0, 1e-3, 1.0, True, False, np.zeros(1), solver.held, NO_BLOCKS)

    e, floored = bending(X)
    fd = _fd_grad(lambda y: bending(y.reshape(-1, 3))[0], X.ravel(), 1e-11).reshape(-1, 3)
    assert np.abs(floored - fd).max() > 1e-3 * np.abs(fd).max()       # the floored one is off ...
    assert np.abs(floored + fix - fd).max() < 1e-4 * np.abs(fd).max()   # ... the corrected one is the energy's
    m.rest_angle[:] = rest


def test_dihedral_sign_and_flat():
    x4 = np.array([[0, 0, 0], [1, 0, 0], [0.5, 1, 0], [0.5, -1, 0]], float)
    assert abs(dihedral(*x4)) < 1e-15
    up, down = x4.copy(), x4.copy()
    up[3, 2], down[3, 2] = 0.5, -0.5
    assert dihedral(*up) == pytest.approx(-dihedral(*down))
    assert abs(dihedral(*up)) == pytest.approx(np.arctan2(0.5, 1.0))


@pytest.mark.parametrize("d", [1e-5, 1e-4, 3e-4, 4.9e-4])
def test_log_barrier_derivatives(d):
    dhat, k = 5e-4, 2e3
    b, db, ddb = log_barrier(d, dhat, k)
    h = 1e-9
    assert db == pytest.approx((log_barrier(d + h, dhat, k)[0] - log_barrier(d - h, dhat, k)[0]) / (2 * h),
                               rel=1e-5)
    assert ddb == pytest.approx((log_barrier(d + h, dhat, k)[1] - log_barrier(d - h, dhat, k)[1]) / (2 * h),
                                rel=1e-5)
    assert db < 0 and b > 0  # pushes up
    assert log_barrier(dhat * 1.01, dhat, k) == (0.0, 0.0, 0.0) and log_barrier(0.0, dhat, k)[0] == np.inf


def test_assembled_sheet_gradient_and_hessian():
    sheet = Sheet.rectangle(0.05, 0.04, SheetConfig(rho_int=8000.0))
    m = sheet.mesh
    X = sheet.X + 1e-3 * RNG.standard_normal(sheet.X.shape)
    X[:, 2] = np.abs(X[:, 2]) + 1e-4  # above the table, some inside the barrier band
    p = sheet.solver.p
    rows, cols = coo_pattern(m.F, m.hinges, len(X))
    vals = np.zeros(len(rows))

    def total(y, hess=False, psd=False):
        return assemble(y.reshape(-1, 3), m.F, m.G, m.area, p["mu"], p["lam"], m.hinges, m.kh, m.rest_angle + 0.1,
                        m.wing, m.mass, p["gravity"], True, p["ztable"], p["dhat"], p["kc"], psd, hess, vals,
                        np.zeros(len(m.mass), np.bool_), NO_BLOCKS)

    e, grad = total(X)
    fd = _fd_grad(lambda y: total(y)[0], X.ravel(), 1e-8)
    assert _rel(grad.ravel(), fd) < 1e-5
    total(X, hess=True, psd=False)
    n = 3 * len(X)
    # The assembled bending part is Gauss–Newton: replace it by the exact hinge Hessians.
    n_tri = 81 * len(m.F)
    vals[n_tri:n_tri + 144 * len(m.hinges)] = exact_hinge_hessians(X, m.hinges, m.kh, m.rest_angle + 0.1).ravel()
    H = np.zeros((n, n))
    np.add.at(H, (rows, cols), vals)
    cols_fd = RNG.choice(n, 12, replace=False)
    for c in cols_fd:
        xp, xm = X.ravel().copy(), X.ravel().copy()
        xp[c] += 1e-8
        xm[c] -= 1e-8
        col = (total(xp)[1].ravel() - total(xm)[1].ravel()) / 2e-8
        assert np.max(np.abs(H[:, c] - col)) < 1e-4 * max(np.max(np.abs(H)), 1.0)
