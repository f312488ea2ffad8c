"""Array conventions used throughout ``ancf`` (documentation only, no code).

Coordinates (Eq. 2)
    Global coordinate vector ``e``: shape (n_dof,), n_dof = 12 n_nodes, node-major. The
    coordinate of node ``n``, slot ``s`` and component ``c`` has index ``12 n + 3 s + c``,
    slot 0 = r, 1 = r_x, 2 = r_y, 3 = r_z; names ``r1 r2 r3 rx1 rx2 rx3 ry1 ry2 ry3 rz1 rz2 rz3``.
    Positions in m, gradients dimensionless.

Element coordinates
    ``e_el``: shape (n_elem, 16, 3); row ``k = 4 n + s`` holds slot ``s`` of local node ``n``,
    so that r = sum_k S_k e_el[k] and the 3 x 48 matrix S_m of Eq. 5 is never formed.
    Flattened, the 48 element coordinates follow the global order (12 n + 3 s + c).

Quadrature fields
    Shape (n_elem, n_qp, ...): element axis first, quadrature point second.

Strain and stress (Voigt)
    [E_xx, E_yy, E_zz, 2 E_yz, 2 E_xz, 2 E_xy] and [S_xx, S_yy, S_zz, S_yz, S_xz, S_xy],
    in the local orthonormal reference frame of the quadrature point (x along the first
    parametric direction, z along the reference normal), Pa for stress.

Einsum letters
    e element, q quadrature point, k/m shape function (16), c/d spatial component (3),
    i/j reference-frame direction (3), I/J Voigt component (6).
"""
