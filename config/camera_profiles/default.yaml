# Camera realism profile "default" (issue 18): a USB global-shutter camera of the blueFOX-200wG
# class (Aptina MT9V034, 752 x 480, 100 deg lens) outdoors in daylight. roost sim, run and the
# campaigns apply it unless --camera-profile names another; --world-set camera.KEY=... still wins.
# Keys are the world's sim.camera parameters (roost modules sim.camera).
camera:
  # Pixel noise, DN (8-bit). The MT9V034's 55 dB peak SNR gives 0.45 DN of shot noise at full
  # scale; read noise, fixed-pattern noise and the 10-to-8-bit readout dominate. 2 DN is that
  # plus margin; one σ for all levels.
  noise_dn: 2.0
  # Exposure, ns: bright daylight with auto-exposure, 2 ms.
  exposure_ns: 2.0e6
  # Auto-exposure and gain changes: Gauss-Markov on brightness (and the exposure time), 2 % σ
  # frame to frame, 5 s correlation.
  gain_walk_sigma: 0.02
  gain_tau_s: 5.0
  # Motion blur on: one sub-exposure per 0.5 px of the image's largest motion over the
  # exposure, at most 16 (hovering: 1; a 2 rad/s roll at 2 ms: about 3).
  blur_samples: 16
  blur_px_per_sample: 0.5
  # Frame stamps: the USB camera's latency and jitter, drawn per airframe (5-30 ms, jitter σ
  # 1-3 ms; facts.md "Airframe tolerances"), are applied.
  stamp_errors: true
  # The lens (an M12 at f/2 on 6 µm pixels: MTF50 0.25-0.35 cycles/px): a Gaussian point
  # spread of σ 0.7 px.
  lens_psf_sigma_px: 0.7
