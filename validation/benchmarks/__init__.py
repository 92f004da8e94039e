"""What is particular to one benchmark: its own quantities, studies, figures and tables.

The workflow's generic stages score and draw every benchmark alike (``validation.scoring``,
``validation.report``); a module here adds what one benchmark needs beyond them:

- ``open_channel``: the inflow/outflow channel's quantities from the SPH run itself;
- ``stepped_spillway``: regime numbers, steady window, surfaces and cavities;
  ``stepped_spillway_figures`` its figures, animation and tables;
- ``turbulent_channel``: histories, statistics from particle rows, window halves, stress;
- ``dam_break_front``: a dam-break scene run in-process and its front against the
  experiment's band, shared by the three dam-break studies;
- ``dam_break``: the wall-treatment study and the study page (which shows the
  stability table, the gate study and the real-air rows as well);
- ``dam_break_stability``, ``dam_break_gate``, ``dam_break_obstacle_jet``,
  ``air_robustness``: the studies the page shows.
"""
