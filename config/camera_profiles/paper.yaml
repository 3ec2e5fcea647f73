# Camera realism profile "paper": the paper's camera as it flew. Fig. 7 (bundle height error
# against altitude) comes from an outdoor flight with RTK-GPS as truth; the paper states the
# camera (MatrixVision blueFOX-200wG, 100 deg lens) but none of its settings. These are what
# that sensor runs at under an overcast sky with auto-exposure and raised gain, and are
# assumptions, not the paper's numbers:
camera:
  # Analogue gain raised for the light: noise ×2 against bright daylight.
  noise_dn: 4.0
  # Exposure 10 ms (5× bright daylight): blur 5× longer for the same motion.
  exposure_ns: 1.0e7
  # Auto-exposure hunting as the view and the sky change: 8 % σ, 2 s.
  gain_walk_sigma: 0.08
  gain_tau_s: 2.0
  blur_samples: 16
  blur_px_per_sample: 0.5
  # Stamps unsynchronised over USB, as on the Odroid (the airframe's drawn latency and jitter).
  stamp_errors: true
  # The same lens as the default profile.
  lens_psf_sigma_px: 0.7
