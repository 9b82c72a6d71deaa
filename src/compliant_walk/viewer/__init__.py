"""``compliant-walk view``: MuJoCo's interactive viewer on the closed loop as it runs.

:mod:`.live` paces the loop to real time, hands the window's mouse perturbation to the
plant and refreshes the window; :mod:`.marks` draws the support polygon, the desired CoM
and the CoPs into the scene; :mod:`.command` is the command line.
"""
