# The static factor graph (fgo_ss, fgo.motion static: GNSS only, one position, a sliding window of epochs), GPS + Galileo ionosphere-free, GRG final orbits/clocks, on the ESBC station day.
# Run from the repository root:  build/bin/gilnav replay --config config/esbc_fgo_static.yaml --out out/esbc_fgo_static
# Score:  build/bin/gilnav eval --truth-xyz 3582104.7655,532590.1789,5232755.1393 --est out/esbc_fgo_static/trajectory.csv --to 431100 --skip 1800
run:
  mode: fgo_ss
input:
  obs: ../shared/data/esbc-2020-177/obs/ESBC00DNK_R_20201770000_01D_30S_MO.crx.gz
  nav: [../shared/data/esbc-2020-177/nav/ESBC00DNK_R_20201770000_01D_MN.rnx.gz]
  sp3: [../shared/data/esbc-2020-177/products/GRG0MGXFIN_20201760000_01D_15M_ORB.SP3.gz,
        ../shared/data/esbc-2020-177/products/GRG0MGXFIN_20201770000_01D_15M_ORB.SP3.gz]
  clk: [../shared/data/esbc-2020-177/products/GRG0MGXFIN_20201770000_01D_30S_CLK.CLK.gz]
  satellite_antex: ../shared/data/esbc-2020-177/products/igs20_pasa_scoa_gps.atx
  receiver_antenna: ../shared/data/esbc-2020-177/products/ngs_abs.pcv
  code_biases: [../shared/data/esbc-2020-177/products/P1C12011.DCB]
ppp:
  systems: [G, E]
  elevation_mask_deg: 10
  code_sigma_m: 0.2   # geodetic receiver (Septentrio PolaRx5): per-frequency code sigma at zenith
fgo:
  motion: static
  solver:
    # 30 s epochs: a time budget far above a solve's few milliseconds, so that the iteration limit and the
    # convergence tests end the solves, not the machine's load (the default 0.1 s is a real-time budget).
    max_time_s: 5
