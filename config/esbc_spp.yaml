# SPP, GPS + Galileo, broadcast ephemerides, Klobuchar, on the ESBC station day (2020-06-25).
# Run from the repository root:  build/bin/gilnav replay --config config/esbc_spp.yaml --out out/esbc_spp
# Score:  build/bin/gilnav eval --truth-xyz 3582104.7655,532590.1789,5232755.1393 --est out/esbc_spp/trajectory.csv --to 431100 --skip 1800
run:
  mode: spp
input:
  obs: ../shared/data/esbc-2020-177/obs/ESBC00DNK_R_20201770000_01D_30S_MO.crx.gz
  nav: [../shared/data/esbc-2020-177/nav/ESBC00DNK_R_20201770000_01D_MN.rnx.gz]
spp:
  systems: [G, E]
  elevation_mask_deg: 10
  ionosphere: klobuchar
  weighting: cn0          # sigma^2 = 0.3^2 10^((45 - C/N0) / 10) m^2 (+ troposphere and Klobuchar terms)
  cn0_ref_dbhz: 45
