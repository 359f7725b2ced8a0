# evaluate-trajectory report: errors in metres and degrees
poses: {estimate: 4541, reference: 4541, matched: 4541}
alignment:
  mode: se3
  scale: 1
  T_ref_est: [0.9998385332720316, 0.004009317746453009, 0.017516642247914965, -1.3227826553665771, -0.003615750364823485, 0.9997415995104237, -0.02244238306507222, 0.3199926279803993, -0.01760209458367823, 0.02237542356131253, 0.9995946711976407, 3.319823737221924, 0, 0, 0, 1]
reference_length_m: 3724.186990597443
ate:
  rmse: 1.3034497145649127
  mean: 1.156997128538876
  median: 1.065624769555669
  std: 0.600282269396776
  min: 0.0693132202147666
  max: 3.587949120678817
  count: 4541
ate_rotation_deg:
  rmse: 0.7563005166348594
  mean: 0.6165164105423965
  median: 0.5278913641297093
  std: 0.4380616246535153
  min: 0.11281953643418226
  max: 6.752584453656219
  count: 4541
rpe:
  delta: 10
  delta_unit: m
  pairs: consecutive
  pair_count: 353
  trans_rmse: 0.22626139282587776
  trans_mean: 0.1690174267233752
  trans_median: 0.13848460635016893
  trans_max: 1.2722091353636513
  rot_rmse_deg: 0.6499442444800575
  rot_mean_deg: 0.23235077419167866
  rot_max_deg: 6.201584187820074
final:
  position: 1.5977156481034658
  heading_deg: 0.05434499195505286
  rotation_deg: 0.5654748986970269
  position_percent_of_path: 0.042901058731402646
  horizontal: 0.9108958790240108
max_error: 3.587949120678817
max_error_stamp: 0
max_horizontal_error: 2.157351524378794
kitti:
  segments: 3283
  trans_percent: 0.699728808469671
  rot_deg_per_m: 0.0025332336474950825
  per_length:
    - {length_m: 100, segments: 445, trans_percent: 1.0090382892364607, rot_deg_per_m: 0.006140565039780349}
    - {length_m: 200, segments: 431, trans_percent: 0.8743781411806457, rot_deg_per_m: 0.003526369380528458}
    - {length_m: 300, segments: 424, trans_percent: 0.780862176135449, rot_deg_per_m: 0.0025283901831649118}
    - {length_m: 400, segments: 416, trans_percent: 0.7188748182803165, rot_deg_per_m: 0.002072131880920646}
    - {length_m: 500, segments: 408, trans_percent: 0.6553196240811028, rot_deg_per_m: 0.0017117349241902973}
    - {length_m: 600, segments: 399, trans_percent: 0.5719929108370243, rot_deg_per_m: 0.001485806075720155}
    - {length_m: 700, segments: 385, trans_percent: 0.49259614958451486, rot_deg_per_m: 0.0012046273873463347}
    - {length_m: 800, segments: 375, trans_percent: 0.41586154112453977, rot_deg_per_m: 0.0010003709372829533}
