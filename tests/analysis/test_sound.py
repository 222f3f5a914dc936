"""The squeak WAV: read it back and check rate, duration, level and tone."""

import numpy as np
import pytest
from scipy.io import wavfile

from hipstudy.analysis.sound import write_squeak_wav
from hipstudy.analysis.spectrum import squeak_spectrum

RATE_HZ = 50_000.0


def test_wav_round_trip(tmp_path):
    t = np.arange(int(RATE_HZ)) / RATE_HZ
    # A 2.5 kHz squeak with a 50 Hz rumble (below the band) and a DC offset.
    x = 3.0 * np.sin(2 * np.pi * 2500.0 * t) + 20.0 * np.sin(2 * np.pi * 50.0 * t) + 5.0
    path = write_squeak_wav(x, RATE_HZ, tmp_path / "sub" / "squeak.wav")
    rate, pcm = wavfile.read(path)
    assert rate == 44100
    assert pcm.dtype == np.int16
    # A 1 s record looped to at least 3 s with whole repetitions, each adding 1 s minus the
    # 10 ms crossfade: 4 x 43 659 + 441 samples (three would be 2.98 s).
    assert pcm.size == 4 * (44100 - 441) + 441
    # Normalised to 0.9 of full scale: the peak lands on it within one quantisation step.
    assert np.max(np.abs(pcm)) == pytest.approx(0.9 * 32767, abs=1.0)
    spec = squeak_spectrum(pcm.astype(float), sample_rate_hz=rate)
    # The squeak survives filtering and resampling; the 50 Hz rumble (16 dB stronger) is
    # out of the band and removed by the 300 Hz high-pass edge. 0.5 % as for the spectrum.
    assert spec.dominant_frequency_hz == pytest.approx(2500.0, rel=0.005)


def test_long_record_is_not_looped(tmp_path):
    t = np.arange(int(4 * RATE_HZ)) / RATE_HZ
    path = write_squeak_wav(np.sin(2 * np.pi * 1000.0 * t), RATE_HZ, tmp_path / "long.wav")
    rate, pcm = wavfile.read(path)
    # 4 s resampled 50 kHz -> 44.1 kHz is exactly 176 400 samples (ratio 441/500).
    assert pcm.size == 176_400


def test_zero_signal_writes_silence(tmp_path):
    path = write_squeak_wav(np.zeros(5000), RATE_HZ, tmp_path / "silence.wav")
    rate, pcm = wavfile.read(path)
    # No division by the zero peak (warnings are errors); silence, still 3 s long.
    assert np.all(pcm == 0)
    assert pcm.size >= 3 * rate


def test_an_interrupted_write_leaves_the_old_file_whole(tmp_path, monkeypatch):
    # The WAV goes to a hidden .partial file renamed over the target when complete: an
    # interruption mid-write (here inside scipy's writer) leaves the previous file as it
    # was and no partial file behind.
    path = write_squeak_wav(np.zeros(5000), RATE_HZ, tmp_path / "squeak.wav")
    before = path.read_bytes()

    def interrupted(filename, rate, data):
        with open(filename, "wb") as out:
            out.write(b"RIFF")  # a few bytes in, then Ctrl-C
        raise KeyboardInterrupt

    monkeypatch.setattr("hipstudy.analysis.sound.wavfile.write", interrupted)
    with pytest.raises(KeyboardInterrupt):
        write_squeak_wav(np.ones(5000), RATE_HZ, path)
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["squeak.wav"]
