"""The studies' default sizes and settings, as plain constants: the command line shows them in its help
without importing the studies (numpy, scipy, scikit-learn, the FMU's tooling). Each study module takes its
defaults from here."""

#: Figures 7-10: SNR 1 to 15 on both top signals of the pair, 75 realizations per cell.
NOISE_SNR_VALUES = tuple(float(s) for s in range(1, 16))
NOISE_RUNS = 75
#: The noise study's pairs of signals (``--pair``): the axial top signals, or the top's rotation.
NOISE_PAIRS = ("axial", "torsion")
#: The top drive's setpoint of the torsional noise study, rad/s (the paper's section 7 runs).
NOISE_TORSION_SPEED = 10.0
#: Table 3: noisy runs per rock and their SNR (the paper's).
TABLE3_RUNS = 75
TABLE3_SNR = 5.0
#: Default training size of the network (the paper's 10000 cost about 5x as long; see docs/studies.md).
ML_RUNS = 2000
#: Table 4: runs per disturbance and their SNR (the paper's text; its caption says 5), and its protocols:
#: the paper's (:mod:`cosim.studies.mismatch.paper`) and the user's (:mod:`cosim.studies.mismatch.user`).
TABLE4_RUNS = 75
TABLE4_SNR = 10.0
TABLE4_PROTOCOLS = ("paper", "user")
#: The calibration-drive study: the record (s) and the SNR of its sensors.
DRIVE_DURATION = 100.0
DRIVE_SNR = 10.0
#: Figures 13-14: the record (s) and the FMU's cells of the full study.
COULOMB_DURATION = 30.0
COULOMB_CELLS = 1000
