# SPP on UrbanNav-HK-Medium-Urban-1 (TST, Hong Kong urban canyon, 2021-05-17), u-blox ZED-F9P,
# broadcast ephemerides only (hksc137c.nav), all usable systems: GPS, GLONASS, Galileo, BeiDou, QZSS
# (the nav file has no QZSS records, so QZSS is listed but has no orbit here).
# Run from the repository root:
#   build/bin/gilnav replay --config config/urbannav_tst_spp.yaml --out out/urbannav_tst_spp
# Score against the SPAN-CPT truth (receiver epochs are 5 ms past the second, the truth is on the
# second, hence the 0.01 s association tolerance):
#   build/bin/gilnav eval --truth ../shared/data/urbannav-tst-2021-05-17/ground_truth/UrbanNav_TST_GT_raw.txt \
#     --est out/urbannav_tst_spp/trajectory.csv --tolerance 0.01
# RTKLIB reference on the same file: scripts/rtklib/urbannav_tst_spp.conf.
run:
  mode: spp
input:
  obs: ../shared/data/urbannav-tst-2021-05-17/gnss/20210517.light-urban.tste.ublox.f9p.obs
  nav: [../shared/data/urbannav-tst-2021-05-17/gnss/hksc137c.nav]
spp:
  systems: [G, R, E, C, J]
  elevation_mask_deg: 10
  ionosphere: klobuchar           # the nav file carries no coefficients: iono_unmodelled_sigma_m applies
  iono_unmodelled_sigma_m: 1.5
  # C/N0 (S1C/S2I) weighting: sigma^2 = 0.3^2 10^((45 - C/N0) / 10) m^2 (sigma-epsilon model); NLOS
  # signals in the canyon arrive weak, so this weights them down.
  weighting: cn0
  code_sigma_m: 0.3
  cn0_ref_dbhz: 45
  cn0_scale_db: 10
  # FDE: exclude the largest positive normalized residual (reflections only lengthen the code range),
  # at most 2 per epoch; an epoch still inconsistent after that is not output.
  raim_method: positive_residual
  max_exclusions: 2
  raim_probability: 0.999
  reject_raim_failure: true
