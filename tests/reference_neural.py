"""A slow, obvious NumPy reference of the vision system, one robot at a time.

Written straight from the paper's equations in float64, with full 2-D
kernels (no separability tricks) and no packing, so that the numba kernels
can be checked against it layer by layer.
"""

import math

import numpy as np

from neural.kernels import FLUSH
from neural.params import VisionParams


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
        self.p = params
        self.h, self.w = height, width
        self.first = True
        z = lambda: np.zeros((height, width))  # noqa: E731
        self.lum = z()
        self.p_hist = [z() for _ in range(params.retina.persistence_frames)]
        self.x_prev = {"on": z(), "off": z()}
        self.d = {"on": z(), "off": z()}
        self.dd = {"on": z(), "off": z()}
        self.spike_hist = []
        self.turning = 0.0

    # Eq. 1
    def retina(self, frame):
        frame = frame.astype(float)
        before = frame if self.first else self.lum
        self.first = False
        a = self.p.retina.persistence_weights
        p = frame - before + sum(a[i] * self.p_hist[i] for i in range(len(a)))
        p = flush(p)
        self.p_hist = [p] + self.p_hist[:-1]
        self.lum = frame
        return p

    # Eq. 2-4
    def lamina(self, p):
        lam = self.p.lamina
        pe = conv2d_same(p, gaussian_2d(lam.excitatory_size_px, lam.excitatory_sigma_px))
        pi = conv2d_same(p, gaussian_2d(lam.inhibitory_size_px, lam.inhibitory_sigma_px))
        b = pe - lam.inhibitory_weight * pi
        return (b + np.abs(b)) / 2, np.abs(b - np.abs(b)) / 2

    # Eq. 5-6: D lags X by one frame
    def adapt(self, name, x):
        d = self.d[name]
        f = np.maximum(x - d, 0.0)
        g = np.where(x >= self.x_prev[name], self.p.rise_coefficient, self.p.decay_coefficient)
        self.d[name] = flush(d + g * (x - d))
        self.x_prev[name] = x
        return f

    # Eq. 7-8
    def lgmd(self, f_on, f_off, neuron):
        m = self.p.medulla
        w_l = np.array(m.lateral_kernel)
        s_on = np.maximum(f_on - m.on_inhibition_bias * conv2d_same(self.dd["on"], w_l), 0)
        s_off = np.maximum(conv2d_same(self.dd["off"], w_l) - m.off_local_bias * f_off, 0)
        return neuron.theta_on * s_on + neuron.theta_off * s_off + neuron.theta_on_off * s_on * s_off

    # Eq. 9
    def dsn(self, f_on, f_off):
        out = np.zeros((self.h, self.w))
        for i in self.p.medulla.correlator_offsets:
            for f, dd in ((f_on, self.dd["on"]), (f_off, self.dd["off"])):
                out[:, : self.w - i] += dd[:, :-i] * f[:, i:] - dd[:, i:] * f[:, :-i]
        return out

    def step(self, frame):
        p = self.p
        n_px = self.h * self.w
        on, off = self.lamina(self.retina(frame))
        f_on, f_off = self.adapt("on", on), self.adapt("off", off)
        s1 = self.lgmd(f_on, f_off, p.lgmd1)
        s2 = self.lgmd(f_on, f_off, p.lgmd2)
        # the models without DSNs leave them out: outputs and map stay 0
        dsn_map = self.dsn(f_on, f_off) if p.uses_dsns else np.zeros((self.h, self.w))
        g = p.delay_coefficient
        self.dd["on"] = flush(self.dd["on"] + g * (f_on - self.dd["on"]))
        self.dd["off"] = flush(self.dd["off"] + g * (f_off - self.dd["off"]))

        def sig(x, k):
            return 1.0 / (1.0 + math.exp(-abs(x) / (n_px * k)))

        def spikes(u, neuron):
            return min(math.floor(math.exp(neuron.k_sp * (u - neuron.threshold))), 10_000)

        below_one = math.nextafter(1.0, 0.0)
        u1 = min(sig(s1.sum(), p.lgmd1.k_sig) - p.lgmd1.delta_c, below_one)
        u2 = min(sig(s2.sum(), p.lgmd2.k_sig) - p.lgmd2.delta_c, below_one)
        x = dsn_map.sum() * p.dsn.correlator_scale
        dc = p.dsn.delta_c
        u = min(max((sig(x, p.dsn.k_sig) - dc) / (1 - dc), 0.0), below_one)
        s_dsn = spikes(u, p.dsn)
        pot = np.array([u1, u2, u if x > 0 else 0.0, -u if x < 0 else 0.0])
        spk = np.array([spikes(u1, p.lgmd1), spikes(u2, p.lgmd2),
                        s_dsn if x > 0 else 0, s_dsn if x < 0 else 0])

        self.spike_hist = (self.spike_hist + [spk])[-p.recognition.window_frames:]
        c = np.sum(self.spike_hist, axis=0)
        pattern, col = self.switch(c)
        target = p.recognition.turning_gain * (pot[2] + pot[3]) if pattern >= 3 else 0.0
        self.turning += p.turning_coefficient * (target - self.turning)
        self.turning = self.turning if abs(self.turning) >= FLUSH else 0.0
        layers = {"on": f_on, "off": f_off, "s_lgmd1": s1, "s_lgmd2": s2, "dsn": dsn_map}
        return pot, spk, pattern, col, self.turning, layers

    def rates(self, c):
        """The two sides' rates over the window, as RecognitionParams.comparison says."""
        model, how = self.p.model, self.p.recognition.comparison
        lgmds = [0, 1] if model != "lgmd2" else [1]
        dsns = [2, 3] if model == "lgmds+dsns" else []
        hist = np.array(self.spike_hist)
        if how == "raw":
            return float(sum(c[j] for j in lgmds)), float(sum(c[j] for j in dsns))
        ceilings = []
        for neuron, top in ((self.p.lgmd1, 1 - self.p.lgmd1.delta_c),
                            (self.p.lgmd2, 1 - self.p.lgmd2.delta_c), (self.p.dsn, 1.0)):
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
        model = self.p.model
        lg = c[1] + (c[0] if model != "lgmd2" else 0)
        lg_rate, ds_rate = self.rates(c)
        if ds_rate > lg_rate:
            return (3 if c[2] >= c[3] else 4), False
        if c[1] > 0:
            return 2, bool(lg >= p_nsp(self.p))
        if model != "lgmd2" and c[0] > 0:
            return 1, False
        return 0, False


def p_nsp(params):
    return params.recognition.collision_spikes
