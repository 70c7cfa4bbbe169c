"""A slow, obvious NumPy reference of the vision system, one robot at a time.

Written straight from the paper's equations in float64, with full 2-D
kernels (no separability tricks), so that the numba kernels can be checked
against it layer by layer (tests/test_neural_kernels.py), and so that the
benchmark can say how much faster they are. Never on a hot path.
"""

import math

import numpy as np

from neural.kernels import FLUSH
from neural.params import VisionParams

__all__ = ["ReferenceVision"]


def gaussian_2d(size, sigma):
    x = np.arange(size) - size // 2
    g = np.exp(-(x[:, None] ** 2 + x[None, :] ** 2) / (2 * sigma**2))
    return g / g.sum()


def conv2d_same(image, kernel):
    """Zero-padded 'same' 2-D convolution, written as a sum of shifted copies."""
    k = np.asarray(kernel, float)
    r = k.shape[0] // 2
    padded = np.pad(image, r)
    out = np.zeros_like(image, dtype=float)
    h, w = image.shape
    for dy in range(k.shape[0]):
        for dx in range(k.shape[1]):
            # symmetric kernels: correlation == convolution
            out += k[dy, dx] * padded[dy:dy + h, dx:dx + w]
    return out


def flush(a):
    return np.where(np.abs(a) >= FLUSH, a, 0.0)


class ReferenceVision:
    def __init__(self, params: VisionParams, height=72, width=99):
        self.params = params
        self.h, self.w = height, width
        self.first = True
        def zeros():
            return np.zeros((height, width))

        self.lum = zeros()
        self.p_hist = [zeros() for _ in range(params.retina.persistence_frames)]
        self.x_prev = {"on": zeros(), "off": zeros()}
        self.adapted = {"on": zeros(), "off": zeros()}  # D (Eq. 5)
        self.delayed = {"on": zeros(), "off": zeros()}  # D' (Eq. 7)
        self.spike_hist = []
        self.turning = 0.0

    # Eq. 1
    def retina(self, frame):
        frame = frame.astype(float)
        before = frame if self.first else self.lum
        self.first = False
        a = self.params.retina.persistence_weights
        p = frame - before + sum(a[i] * self.p_hist[i] for i in range(len(a)))
        p = flush(p)
        self.p_hist = [p] + self.p_hist[:-1]
        self.lum = frame
        return p

    # Eq. 2-4
    def lamina(self, p):
        lam = self.params.lamina
        pe = conv2d_same(p, gaussian_2d(lam.excitatory_size_px, lam.excitatory_sigma_px))
        pi = conv2d_same(p, gaussian_2d(lam.inhibitory_size_px, lam.inhibitory_sigma_px))
        b = pe - lam.inhibitory_weight * pi
        return (b + np.abs(b)) / 2, np.abs(b - np.abs(b)) / 2

    # Eq. 5-6: D lags X by one frame
    def adapt(self, name, x):
        d = self.adapted[name]
        f = np.maximum(x - d, 0.0)
        g = np.where(x >= self.x_prev[name], self.params.rise_coefficient,
                     self.params.decay_coefficient)
        self.adapted[name] = flush(d + g * (x - d))
        self.x_prev[name] = x
        return f

    # Eq. 7-8
    def lgmd(self, f_on, f_off, neuron):
        m = self.params.medulla
        w_l = np.array(m.lateral_kernel)
        s_on = np.maximum(f_on - m.on_inhibition_bias * conv2d_same(self.delayed["on"], w_l), 0)
        s_off = np.maximum(conv2d_same(self.delayed["off"], w_l) - m.off_local_bias * f_off, 0)
        return (neuron.theta_on * s_on + neuron.theta_off * s_off
                + neuron.theta_on_off * s_on * s_off)

    # Eq. 9
    def dsn(self, f_on, f_off):
        out = np.zeros((self.h, self.w))
        for i in self.params.medulla.correlator_offsets:
            for f, delayed in ((f_on, self.delayed["on"]), (f_off, self.delayed["off"])):
                out[:, : self.w - i] += delayed[:, :-i] * f[:, i:] - delayed[:, i:] * f[:, :-i]
        return out

    def step(self, frame):
        params = self.params
        n_px = self.h * self.w
        on, off = self.lamina(self.retina(frame))
        f_on, f_off = self.adapt("on", on), self.adapt("off", off)
        s1 = self.lgmd(f_on, f_off, params.lgmd1)
        s2 = self.lgmd(f_on, f_off, params.lgmd2)
        # the models without DSNs leave them out: outputs and map stay 0
        dsn_map = self.dsn(f_on, f_off) if params.uses_dsns else np.zeros((self.h, self.w))
        g = params.delay_coefficient
        self.delayed["on"] = flush(self.delayed["on"] + g * (f_on - self.delayed["on"]))
        self.delayed["off"] = flush(self.delayed["off"] + g * (f_off - self.delayed["off"]))

        def sig(x, k):
            return 1.0 / (1.0 + math.exp(-abs(x) / (n_px * k)))

        def spikes(u, neuron):
            return min(math.floor(math.exp(neuron.k_sp * (u - neuron.threshold))), 10_000)

        below_one = math.nextafter(1.0, 0.0)
        u1 = min(sig(s1.sum(), params.lgmd1.k_sig) - params.lgmd1.delta_c, below_one)
        u2 = min(sig(s2.sum(), params.lgmd2.k_sig) - params.lgmd2.delta_c, below_one)
        x = dsn_map.sum() * params.dsn.correlator_scale
        dc = params.dsn.delta_c
        u = min(max((sig(x, params.dsn.k_sig) - dc) / (1 - dc), 0.0), below_one)
        s_dsn = spikes(u, params.dsn)
        pot = np.array([u1, u2, u if x > 0 else 0.0, -u if x < 0 else 0.0])
        spk = np.array([spikes(u1, params.lgmd1), spikes(u2, params.lgmd2),
                        s_dsn if x > 0 else 0, s_dsn if x < 0 else 0])

        self.spike_hist = (self.spike_hist + [spk])[-params.recognition.window_frames:]
        c = np.sum(self.spike_hist, axis=0)
        pattern, col = self.switch(c)
        target = params.recognition.turning_gain * (pot[2] + pot[3]) if pattern >= 3 else 0.0
        self.turning += params.turning_coefficient * (target - self.turning)
        self.turning = self.turning if abs(self.turning) >= FLUSH else 0.0
        layers = {"on": f_on, "off": f_off, "s_lgmd1": s1, "s_lgmd2": s2, "dsn": dsn_map}
        return pot, spk, pattern, col, self.turning, layers

    def rates(self, c):
        """The two sides' rates over the window, as RecognitionParams.comparison says."""
        model, how = self.params.model, self.params.recognition.comparison
        lgmds = [0, 1] if model != "lgmd2" else [1]
        dsns = [2, 3] if model == "lgmds+dsns" else []
        hist = np.array(self.spike_hist)
        if how == "raw":
            return float(sum(c[j] for j in lgmds)), float(sum(c[j] for j in dsns))
        ceilings = []
        lgmd1, lgmd2 = self.params.lgmd1, self.params.lgmd2
        for neuron, top in ((lgmd1, 1 - lgmd1.delta_c), (lgmd2, 1 - lgmd2.delta_c),
                            (self.params.dsn, 1.0)):
            ceilings.append(math.floor(math.exp(neuron.k_sp * (top - neuron.threshold))))
        if how == "capped":
            cap = sum(ceilings[j] for j in lgmds)
            lg = sum(min(row[lgmds].sum(), cap) for row in hist)
            ds = sum(min(row[dsns].sum(), cap) for row in hist) if dsns else 0
            return float(lg), float(ds)
        ceil = [max(ceilings[0], 1), max(ceilings[1], 1), max(ceilings[2], 1), max(ceilings[2], 1)]
        lg = np.mean([c[j] / ceil[j] for j in lgmds])
        ds = sum(c[j] / ceil[j] for j in dsns) if dsns else 0.0
        return float(lg), float(ds)

    def switch(self, c):
        model = self.params.model
        lg = c[1] + (c[0] if model != "lgmd2" else 0)
        lg_rate, ds_rate = self.rates(c)
        if ds_rate > lg_rate:
            return (3 if c[2] >= c[3] else 4), False
        if c[1] > 0:
            return 2, bool(lg >= self.params.recognition.collision_spikes)
        if model != "lgmd2" and c[0] > 0:
            return 1, False
        return 0, False
