"""The three-layer law of the wall and the friction velocity u* of (17).

    u+ = y+                               y+ <= Y_SUB          (viscous sublayer)
    u+ = A ln(y+) + C                     Y_SUB < y+ <= Y_LOG   (buffer layer)
    u+ = ln(y+) / KAPPA + B               y+ > Y_LOG           (log layer)

with u+ = U/u*, y+ = y u*/nu.  kappa = 0.41 and B = 5.2 are the common
constants (e.g. Pope 2000, sec. 7.1); the sublayer ends at y+ = 5 and the log
layer starts at y+ = 30 (von Karman's three-layer law).  A and C are not
taken from a fit: they make the buffer layer meet both neighbours exactly,
so u+(y+) is continuous (von Karman's own 5 ln y+ - 3.05 misses by 0.05).
In the sublayer u*^2 = nu U / y, i.e. the wall stress reduces to the
laminar shear mu U / r_n.
"""
import math

from .jit import jit

KAPPA = 0.41
B_LOG = 5.2
Y_SUB = 5.0
Y_LOG = 30.0
_U_LOG = math.log(Y_LOG) / KAPPA + B_LOG
A_BUFFER = (_U_LOG - Y_SUB) / math.log(Y_LOG / Y_SUB)
C_BUFFER = Y_SUB - A_BUFFER * math.log(Y_SUB)


@jit
def u_plus(y_plus):
    """u+(y+) of the three-layer law."""
    if y_plus <= Y_SUB:
        return y_plus
    if y_plus <= Y_LOG:
        return A_BUFFER * math.log(y_plus) + C_BUFFER
    return math.log(y_plus) / KAPPA + B_LOG


@jit
def _du_plus(y_plus):
    if y_plus <= Y_SUB:
        return 1.0
    if y_plus <= Y_LOG:
        return A_BUFFER / y_plus
    return 1.0 / (KAPPA * y_plus)


@jit
def u_star(U, y, nu):
    """Friction velocity u* >= 0 with U/u* = u+(y u*/nu), for speed U at distance y.

    Solves Re_y = U y / nu = y+ u+(y+) for y+ (monotone) by Newton's method;
    in the sublayer this is exact in one step: u* = sqrt(nu U / y).
    """
    if U <= 0.0 or y <= 0.0:
        return 0.0
    re_y = U * y / nu
    if re_y <= Y_SUB * Y_SUB:
        return math.sqrt(nu * U / y)
    yp = math.sqrt(re_y)  # sublayer guess, an overestimate beyond it
    for _ in range(50):
        f = yp * u_plus(yp) - re_y
        df = u_plus(yp) + yp * _du_plus(yp)
        step = f / df
        yp -= step
        if yp < Y_SUB:
            yp = Y_SUB
        if abs(step) < 1e-12 * yp:
            break
    return yp * nu / y
