# Camera realism profile "paper": the paper's camera as it flew indoors (the 10.6 h, 48-sortie
# run whose tag heights Fig. 7 shows). The paper states the camera (MatrixVision blueFOX-200wG,
# 100 deg lens) but not its settings; these are what that sensor needs under hall lighting of
# a few hundred lux, and are assumptions, not the paper's numbers:
camera:
  # Analogue gain raised for the light: noise ×2 against daylight.
  noise_dn: 4.0
  # Exposure 10 ms (5× daylight): blur 5× longer for the same motion.
  exposure_ns: 1.0e7
  # Auto-exposure hunting under mains-flicker and changing view: 8 % σ, 2 s.
  gain_walk_sigma: 0.08
  gain_tau_s: 2.0
  blur_samples: 16
  blur_px_per_sample: 0.5
  # Stamps unsynchronised over USB, as on the Odroid (the airframe's drawn latency and jitter).
  stamp_errors: true
  # The same lens as the default profile.
  lens_psf_sigma_px: 0.7
