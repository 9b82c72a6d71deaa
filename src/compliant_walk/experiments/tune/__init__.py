"""``compliant-walk tune``: CMA-ES over named ``[controller]`` gains, scored on a scenario suite.

:mod:`.space` is what is searched (gains and bounds), :mod:`.objective` how a candidate is
scored from its runs' summaries, :mod:`.log` the evaluation log that makes a tuning
resumable, :mod:`.search` the loop on the sweep executor, :mod:`.report` what it writes.
"""
