"""EMG forward model: muscle activations -> the electrodes of an amplifier, as
amplitude-modulated noise.

Eight forearm muscle groups, each a band-limited Gaussian source whose amplitude follows its
activation, are mixed into electrodes evenly spaced around the forearm by a gain matrix that
depends on where each muscle lies (Hogan & Mann 1980), then delivered as the amplifier does
(:data:`AMPLIFIERS`): a Myo's 8 electrodes at 200 Hz, 15-95 Hz (the band measured on the real
Myo recordings in tests/data), quantised to int8 with saturation; a Delsys-Trigno-like
16-electrode band at 2 kHz, 20-450 Hz, in volts (baseline noise 750 nV RMS); a 16-bit
amplifier's counts at 1 kHz.

Besides the hand's shape (latent spread, size, curl) and the two gestures, the muscles take
part in wrist motions (flexion, extension, abduction = radial deviation, adduction = ulnar
deviation) and in isometric grips of three grasp poses (power, precision, pinch), each with
its own muscle pattern scaled by the effort in [0, 1].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

MUSCLES = ("FDS", "FDP", "EDC", "EPL_APL", "FCR", "ECR", "FCU", "ECU")
# angle around the forearm (deg), angular width (deg), depth attenuation
_ANATOMY = np.array(
    [
        [200.0, 45.0, 1.0],  # flexor digitorum superficialis: closes the hand
        [235.0, 70.0, 0.6],  # flexor digitorum profundus (deep): curls the fingers
        [20.0, 45.0, 1.0],  # extensor digitorum: opens the hand
        [70.0, 40.0, 0.8],  # thumb extensor/abductor group: spreads thumb and fingers
        [160.0, 40.0, 0.9],  # wrist flexor
        [320.0, 40.0, 0.9],  # wrist extensor, radial (extensor carpi radialis)
        [255.0, 35.0, 0.85],  # wrist flexor, ulnar (flexor carpi ulnaris)
        [100.0, 35.0, 0.85],  # wrist extensor, ulnar (extensor carpi ulnaris)
    ]
)
# co-contraction level of each muscle during an isometric contraction
_CONTRACTION = np.array([0.75, 0.6, 0.7, 0.45, 0.8, 0.8, 0.75, 0.75])
WRIST_MOTIONS = ("flexion", "extension", "abduction", "adduction")
# activation of each muscle (columns as MUSCLES) during each wrist motion at full effort
_WRIST = np.array(
    [
        [0.25, 0.1, 0.0, 0.0, 0.8, 0.0, 0.8, 0.0],
        [0.0, 0.0, 0.3, 0.1, 0.0, 0.8, 0.0, 0.7],
        [0.0, 0.0, 0.05, 0.35, 0.6, 0.7, 0.0, 0.0],
        [0.0, 0.0, 0.05, 0.0, 0.0, 0.0, 0.7, 0.8],
    ]
)
GRASPS = ("power", "precision", "pinch")
# activation of each muscle during an isometric grip in each grasp pose at full effort
_GRIP = np.array(
    [
        [0.8, 0.7, 0.3, 0.2, 0.3, 0.4, 0.35, 0.3],
        [0.45, 0.8, 0.35, 0.6, 0.2, 0.3, 0.1, 0.15],
        [0.75, 0.25, 0.2, 0.75, 0.15, 0.25, 0.05, 0.1],
    ]
)


@dataclass(frozen=True)
class Amplifier:
    """An EMG amplifier: electrodes, its usual rate Hz and frame length, sample type and units,
    the EMG band Hz, the full-scale amplitude of a maximal contraction and the electrode noise
    (both in the output's units), and the output's range (None: float, no clipping)."""

    name: str
    channels: int
    rate_hz: float
    samples_per_frame: int
    sample_type: str
    units: str
    band_hz: tuple[float, float]
    full_scale: float
    noise: float
    limits: tuple[float, float] | None


AMPLIFIERS = {
    a.name: a
    for a in (
        Amplifier("myo", 8, 200.0, 2, "int8", "counts", (15.0, 95.0), 45.0, 1.0, (-128, 127)),
        Amplifier("trigno16", 16, 2000.0, 20, "float32", "V", (20.0, 450.0), 4e-4, 7.5e-7, None),
        Amplifier(
            "int16", 16, 1000.0, 10, "int16", "counts", (20.0, 450.0), 3000.0, 20.0, (-32768, 32767)
        ),
    )
}


@dataclass(frozen=True)
class Physiology:
    """One operator wearing one armband: electrode gains (channels, muscles)."""

    gains: np.ndarray
    full_scale_counts: float = 45.0  # a maximal contraction on a Myo, counts

    @classmethod
    def for_operator(cls, operator: int, channels: int = 8) -> Physiology:
        rng = np.random.default_rng(10_000 + operator)
        rotation = rng.uniform(-25.0, 25.0)
        strength = rng.uniform(0.75, 1.25, size=len(MUSCLES))
        electrodes = np.arange(channels) * 360.0 / channels + rotation
        delta = (electrodes[:, None] - _ANATOMY[None, :, 0] + 180.0) % 360.0 - 180.0
        gains = _ANATOMY[:, 2] * strength * np.exp(-0.5 * (delta / _ANATOMY[:, 1]) ** 2)
        return cls(gains=gains)

    def donned(self, rng: np.random.Generator) -> Physiology:
        """The same operator after putting the band on again: electrode contact varies 5 %."""
        contact = 1.0 + 0.05 * rng.standard_normal(self.gains.shape[0])
        return Physiology(self.gains * contact[:, None], self.full_scale_counts)


def activations(
    latent: np.ndarray,
    spread_g: np.ndarray,
    contract_g: np.ndarray,
    wrist: np.ndarray | None = None,
    grip: np.ndarray | None = None,
) -> np.ndarray:
    """Muscle activations (n, 8) in [0, 1] from latent (n, 3), gesture weights (n,), and the
    efforts of the wrist motions (n, 4) and grasp grips (n, 3) in [0, 1]."""
    spread, size, curl = latent[:, 0], latent[:, 1], latent[:, 2]
    closed = 1.0 - size
    act = np.stack(
        [
            0.05 + 0.55 * closed**1.3 + 0.15 * curl,
            0.05 + 0.2 * closed + 0.5 * curl**1.2,
            0.05 + 0.45 * size**1.5 + 0.1 * spread + 0.45 * spread_g,
            0.04 + 0.25 * spread + 0.55 * spread_g,
            0.05 + 0.05 * closed,
            0.06 + 0.08 * size,
            0.05 + 0.05 * closed,
            0.05 + 0.05 * size,
        ],
        axis=1,
    )
    act = act + contract_g[:, None] * _CONTRACTION[None, :]
    if wrist is not None:
        act = act + wrist @ _WRIST
    if grip is not None:
        act = act + grip @ _GRIP
    return np.clip(act, 0.0, 1.0)


class EmgGenerator:
    """Stateful generator of EMG (n, channels) from muscle activations (n, muscles), as the
    ``amplifier`` delivers it (a Myo by default: int8 counts)."""

    def __init__(
        self,
        physiology: Physiology,
        fs_hz: float,
        rng: np.random.Generator,
        amplifier: Amplifier = AMPLIFIERS["myo"],
    ) -> None:
        from scipy import signal  # here, not at import: it costs ~1.5 s that --help needs not

        self.phys, self.amp = physiology, amplifier
        self.source_rng, self.noise_rng = rng.spawn(2)
        self._sosfilt = signal.sosfilt
        low, high = amplifier.band_hz
        self.sos = signal.butter(
            4, [low, min(high, 0.475 * fs_hz)], "bandpass", fs=fs_hz, output="sos"
        )
        self.scale = amplifier.full_scale / AMPLIFIERS["myo"].full_scale
        impulse = signal.sosfilt(self.sos, np.r_[1.0, np.zeros(2000)])
        self.gain = 1.0 / np.sqrt(np.sum(impulse**2))
        self.zi = np.zeros((self.sos.shape[0], 2, len(MUSCLES)))
        self.drift = np.ones(physiology.gains.shape[0])  # slow change of electrode contact

    def generate(self, act: np.ndarray) -> np.ndarray:
        white = self.source_rng.standard_normal(act.shape)
        sources, self.zi = self._sosfilt(self.sos, white, axis=0, zi=self.zi)
        sources *= self.gain * act * self.phys.full_scale_counts * self.scale
        emg = (sources @ self.phys.gains.T) * self.drift
        emg += self.amp.noise * self.noise_rng.standard_normal(emg.shape)
        if self.amp.limits is None:
            return emg.astype(self.amp.sample_type)
        return np.clip(np.rint(emg), *self.amp.limits).astype(self.amp.sample_type)
