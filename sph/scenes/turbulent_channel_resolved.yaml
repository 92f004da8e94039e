name: turbulent_channel_resolved
base: turbulent_channel
description: >
  The turbulent channel (turbulent_channel: the lid variant, Re_tau = 800,
  the wall-layer wall model) with the combination of issue 21's options that
  put the largest share of the mean shear on the resolved Reynolds stress
  -rho u'v' rather than on the pressure pairs of the particle arrangement:
  the paper's cubic spline at h = 1.8 r0 instead of 1.3 r0. The name is the issue's goal, not a claim: which of its targets
  this scene meets and by how much it misses the others is in
  docs/findings/turbulent_channel.md, and on the report's turbulent_channel
  page beside the paper's scheme over the same window.
particles:
  # a wider kernel: more neighbours lower SPH's zeroth-order error on a disordered arrangement (Read,
  # Hayfield & Agertz 2010; Dehnen & Aly 2012), the error whose mean part in shear the pressure pairs
  # carry between rows, and the rise of the kernel sum with disorder, which at 1.3 r0 makes the
  # arrangement store a resolved vortex's energy as compression (scripts/taylor_green.py). Considered and not taken: Wendland C2 at 2.2 r0 (particles.kernel), the
  # difference form of the pressure gradient with shifting everywhere, shifting everywhere, the wall
  # layer's remedy at this h (its images' restoring is weaker than the drift), the RKGC pressure term
  # (physics.pressure_gradient: rkgc; the identity within 2h of a wall, so nothing at this h in a
  # channel of H/8-H/10, and noise where it acts at 1.3 r0), less delta-SPH (density_diffusion.delta
  # 0.02: with the paper's kernel a better log law and the same share, with this kernel a smaller share).
  # Measured: docs/findings/turbulent_channel.md
  h_over_spacing: 1.8
