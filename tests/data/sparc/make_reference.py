"""SPARC reference values for tests/invariants/invariants_test.cpp, from the reference
implementation of Balasubramanian, Melendez-Calderon, Roby-Brami & Burdet (2015), J.
NeuroEng. Rehabil. 12:112 (their published Python `sparc`, transcribed). Run with Debian's
python3-numpy: /usr/bin/python3 tests/data/sparc/make_reference.py"""
import numpy as np


def sparc(movement, fs, padlevel=4, fc=10.0, amp_th=0.05):
    nfft = int(pow(2, np.ceil(np.log2(len(movement))) + padlevel))
    f = np.arange(0, fs, fs / nfft)
    Mf = abs(np.fft.fft(movement, nfft))
    Mf = Mf / max(Mf)
    fc_inx = ((f <= fc) * 1).nonzero()
    f_sel = f[fc_inx]
    Mf_sel = Mf[fc_inx]
    inx = ((Mf_sel >= amp_th) * 1).nonzero()[0]
    fc_inx = range(inx[0], inx[-1] + 1)
    f_sel = f_sel[fc_inx]
    Mf_sel = Mf_sel[fc_inx]
    return -sum(np.sqrt(pow(np.diff(f_sel) / (f_sel[-1] - f_sel[0]), 2) + pow(np.diff(Mf_sel), 2)))


tau = np.arange(201) / 200.0  # a 1-s minimum-jerk reach at 200 Hz, L = 1
one = 30 * tau ** 2 * (1 - tau) ** 2
print("minimum jerk, 1 s, 200 Hz: %.15f" % sparc(one, 200.0))
two = one + 0.6 * np.interp(tau, tau * 0.5 + 0.45, one, left=0, right=0) * 2  # a second, shorter bump
print("two bumps: %.15f" % sparc(two, 200.0))
