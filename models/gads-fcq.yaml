# GADS learned grasp-quality model sidecar (sim/learn/train.py)
format: "gads-learned-quality-model/1"
layout:
  num_angles: 16
  num_depths: 16
  stride: 4
input:
  scale: 0.05
  clip: 4.0
network:
  file: "gads-fcq.onnx"
  weights: "pretrain"
  input: "depth"
  output: "quality"
  opset: 11
  ops: ["Conv", "Relu", "Sigmoid"]
  combine: "mean"
  residual_offset: null
  mean_weight: 0.5
  architecture: "conv5x5 s2 p2 (1->8) ReLU; conv3x3 s2 p1 (8->16) ReLU; conv3x3 p1 (16->16) ReLU; conv3x3 dil2 p2 (16->16) ReLU; conv3x3 dil4 p4 (16->16) ReLU; conv1x1 (16->L*K); Sigmoid"
  channels: 256
  channel_index: "a*K + k"
  macs_per_256x256: 53084160
  receptive_field: 65
  parameters: 12688
training:
  seed: 1
  threads: 2
  input:
    scale: 0.05
    clip: 4.0
  split:
    val_scene_modulo: 5
    val_scene_remainder: 4
    heldout_objects: ["mug", "hex_block", "user_YcbPear"]
    heldout_exclude_views: false
    unknown_scene_views: "drop"
  model:
    init_final_bias: -2.0
    channels: [8, 16, 16, 16, 16]
  pretrain:
    epochs: 40
    batch_size: 8
    crop: 128
    crops_per_view: 2
    lr: 0.002
    lr_final: 0.0001
    weight_decay: 0.0
    zero_weight: 0.05
    grad_clip: 5.0
    augment: true
  augment:
    probability: 0.7
    sigma_0: 0.0005
    sigma_2: 0.002
    edge_threshold: 0.01
    edge_dropout: 0.5
    shadow_radius: 3
    random_dropout: 0.002
  finetune:
    epochs: 10
    batch_size: 4
    crop: 0
    lr: 0.0005
    lr_final: 3.0e-05
    weight_decay: 0.0
    distill_weight: 0.1
    zero_weight: 0.05
    class_balance: "none"
    max_pos_weight: 5.0
    grad_clip: 5.0
    freeze_layers: 0
    augment: null
    select: "last"
    combine: "replace"
    residual_l2: 0.1
  validate:
    top_fractions: [0.1, 0.2]
    min_rows: 30
    min_per_class: 5
    bootstrap: 200
  export:
    stem: "gads-fcq"
    opset: 11
    reference_size: 64
    model: "pretrain"
    calibrate: true
    combine: "mean"
    mean_weight: 0.5
  quick: false
data:
  created: "2026-12-23T21:37:45Z"
  data_dirs: ["/work/main/out/learn/data-builtin", "/work/main/out/learn/data-ycb", "/work/main/out/learn/data-builtin-high"]
  datagen:
    - format: "gads-datagen/1"
      layout:
        num_angles: 16
        num_depths: 16
        stride: 4
      view:
        width: 256
        height: 256
      depth_offsets: [0.011093749664723873, 0.01328125037252903, 0.015468750149011612, 0.017656249925494194, 0.019843749701976776, 0.022031249478459358, 0.02421874925494194, 0.02640625089406967, 0.028593750670552254, 0.030781250447034836, 0.03296874836087227, 0.03515625, 0.03734375163912773, 0.039531249552965164, 0.041718751192092896, 0.04390624910593033]
      seed: 1000
      objects: "builtin"
      conditions: ["light", "dense"]
      scenes: 20
      views_per_scene: 4
      random_grasps: 8
      quality_model: "analytic"
    - format: "gads-datagen/1"
      layout:
        num_angles: 16
        num_depths: 16
        stride: 4
      view:
        width: 256
        height: 256
      depth_offsets: [0.011093749664723873, 0.01328125037252903, 0.015468750149011612, 0.017656249925494194, 0.019843749701976776, 0.022031249478459358, 0.02421874925494194, 0.02640625089406967, 0.028593750670552254, 0.030781250447034836, 0.03296874836087227, 0.03515625, 0.03734375163912773, 0.039531249552965164, 0.041718751192092896, 0.04390624910593033]
      seed: 1000
      objects: "../shared/data/objects/ycb-dev"
      conditions: ["light", "dense"]
      scenes: 10
      views_per_scene: 4
      random_grasps: 8
      quality_model: "analytic"
    - format: "gads-datagen/1"
      layout:
        num_angles: 16
        num_depths: 16
        stride: 4
      view:
        width: 256
        height: 256
      depth_offsets: [0.011093749664723873, 0.01328125037252903, 0.015468750149011612, 0.017656249925494194, 0.019843749701976776, 0.022031249478459358, 0.02421874925494194, 0.02640625089406967, 0.028593750670552254, 0.030781250447034836, 0.03296874836087227, 0.03515625, 0.03734375163912773, 0.039531249552965164, 0.041718751192092896, 0.04390624910593033]
      seed: 2000
      objects: "builtin"
      conditions: ["light", "dense"]
      scenes: 20
      views_per_scene: 4
      random_grasps: 8
      quality_model: "analytic"
  units: 100
  views: 647
  labels: 5817
  views_per_split:
    train: 516
    val: 131
  units_per_split:
    train: 80
    val: 20
  splits:
    all:
      labels: 5817
      successes: 5300
      success_rate: 0.9111225717723913
      per_outcome:
        success: 5300
        closed_on_nothing: 303
        slipped_in_lift: 211
        not_lifted: 0
        pregrasp_collision: 3
      blocked: 444
      per_source:
        best:
          labels: 646
          success_rate: 0.9643962848297214
        good:
          labels: 2585
          success_rate: 0.9384912959381044
        random:
          labels: 2586
          success_rate: 0.8704563031709204
      per_condition:
        dense:
          labels: 3024
          success_rate: 0.9057539682539683
        light:
          labels: 2793
          success_rate: 0.9169351951306839
      targets: 27
    train:
      labels: 4098
      successes: 3721
      success_rate: 0.9080039043435822
      per_outcome:
        success: 3721
        closed_on_nothing: 219
        slipped_in_lift: 156
        not_lifted: 0
        pregrasp_collision: 2
      blocked: 318
      per_source:
        best:
          labels: 437
          success_rate: 0.9588100686498856
        good:
          labels: 1802
          success_rate: 0.9367369589345172
        random:
          labels: 1859
          success_rate: 0.8682087143625605
      per_condition:
        dense:
          labels: 2078
          success_rate: 0.9090471607314725
        light:
          labels: 2020
          success_rate: 0.906930693069307
      targets: 24
    val_scenes:
      labels: 1081
      successes: 988
      success_rate: 0.913968547641073
      per_outcome:
        success: 988
        closed_on_nothing: 53
        slipped_in_lift: 39
        not_lifted: 0
        pregrasp_collision: 1
      blocked: 65
      per_source:
        best:
          labels: 119
          success_rate: 0.9663865546218487
        good:
          labels: 479
          success_rate: 0.954070981210856
        random:
          labels: 483
          success_rate: 0.8612836438923396
      per_condition:
        dense:
          labels: 569
          success_rate: 0.8910369068541301
        light:
          labels: 512
          success_rate: 0.939453125
      targets: 22
    heldout_objects:
      labels: 638
      successes: 591
      success_rate: 0.9263322884012539
      per_outcome:
        success: 591
        closed_on_nothing: 31
        slipped_in_lift: 16
        not_lifted: 0
        pregrasp_collision: 0
      blocked: 61
      per_source:
        best:
          labels: 90
          success_rate: 0.9888888888888889
        good:
          labels: 304
          success_rate: 0.9243421052631579
        random:
          labels: 244
          success_rate: 0.9057377049180327
      per_condition:
        dense:
          labels: 377
          success_rate: 0.9098143236074271
        light:
          labels: 261
          success_rate: 0.9501915708812261
      targets: 3
    excluded:
      labels: 0
      successes: 0
      success_rate: null
      per_outcome:
        success: 0
        closed_on_nothing: 0
        slipped_in_lift: 0
        not_lifted: 0
        pregrasp_collision: 0
      blocked: 0
      per_source: {}
      per_condition: {}
      targets: 0
  split_rule:
    val_scenes: "scene % 5 == 4"
    heldout_objects: ["mug", "hex_block", "user_YcbPear"]
  checks:
    units_with_several_scenes: 0
    units_without_views: 0
    views_without_labels: 0
    max_abs_analytic_npy_vs_column: 0.0019607254901960747
    labels_on_zero_analytic_cell: 6
  units_per_dir:
    /work/main/out/learn/data-builtin: 40
    /work/main/out/learn/data-ycb: 20
    /work/main/out/learn/data-builtin-high: 40
validation:
  val_scenes:
    rows: 1081
    success_rate: 0.913968547641073
    learned:
      roc_auc: 0.6826977493361195
      precision_top_10%: 0.9541284403669725
      precision_top_20%: 0.9585253456221198
      roc_auc_ci95: [0.6224845663993426, 0.7469914644709276]
    pretrained:
      roc_auc: 0.7262744329807148
      precision_top_10%: 0.9724770642201835
      precision_top_20%: 0.9723502304147466
      roc_auc_ci95: [0.670257034725453, 0.774615080892347]
    analytic:
      roc_auc: 0.7205933568412346
      precision_top_10%: 0.981651376146789
      precision_top_20%: 0.967741935483871
      roc_auc_ci95: [0.6600003557119125, 0.7923392175213216]
    source_random:
      rows: 483
      success_rate: 0.8612836438923396
      learned:
        roc_auc: 0.6381673363949484
        precision_top_10%: 0.9183673469387755
        precision_top_20%: 0.9278350515463918
        roc_auc_ci95: [0.5608889077179506, 0.7085581036599592]
      analytic:
        roc_auc: 0.6739380022962113
        precision_top_10%: 0.9795918367346939
        precision_top_20%: 0.9175257731958762
        roc_auc_ci95: [0.6003384468934474, 0.7370942469624376]
  heldout_objects:
    rows: 638
    success_rate: 0.9263322884012539
    learned:
      roc_auc: 0.7366166252655074
      precision_top_10%: 0.984375
      precision_top_20%: 0.9609375
      roc_auc_ci95: [0.6496787916717424, 0.8070267567834164]
    pretrained:
      roc_auc: 0.8517838499477985
      precision_top_10%: 0.984375
      precision_top_20%: 0.9921875
      roc_auc_ci95: [0.7734964331003292, 0.9087193747917839]
    analytic:
      roc_auc: 0.6978075386110811
      precision_top_10%: 1.0
      precision_top_20%: 1.0
      roc_auc_ci95: [0.6265104374398709, 0.7559259492656984]
    source_random:
      rows: 244
      success_rate: 0.9057377049180327
      learned:
        roc_auc: 0.6999803265787921
        precision_top_10%: 0.96
        precision_top_20%: 0.9591836734693877
        roc_auc_ci95: [0.5583195176153678, 0.8202481632367072]
      analytic:
        roc_auc: 0.6411567971670273
        precision_top_10%: 0.96
        precision_top_20%: 0.9387755102040817
        roc_auc_ci95: [0.518148076732249, 0.7543083719092687]
  train:
    rows: 4098
    success_rate: 0.9080039043435822
    learned:
      roc_auc: 0.840584338513149
      precision_top_10%: 1.0
      precision_top_20%: 0.998780487804878
      roc_auc_ci95: [0.8190660957667535, 0.8605966580384433]
    pretrained:
      roc_auc: 0.7575670953517102
      precision_top_10%: 0.9926829268292683
      precision_top_20%: 0.9865853658536585
      roc_auc_ci95: [0.732510432599732, 0.7831417727577119]
    analytic:
      roc_auc: 0.6935673006529005
      precision_top_10%: 0.9658536585365853
      precision_top_20%: 0.9682926829268292
      roc_auc_ci95: [0.6697398690175728, 0.7227011076368766]
    source_best:
      rows: 437
      success_rate: 0.9588100686498856
      learned:
        roc_auc: 0.8888888888888888
        precision_top_10%: 1.0
        precision_top_20%: 1.0
        roc_auc_ci95: [0.8291989697641988, 0.942372499922062]
      analytic:
        roc_auc: 0.7975338106603023
        precision_top_10%: 0.9772727272727273
        precision_top_20%: 0.9886363636363636
        roc_auc_ci95: [0.6755857663417688, 0.9064547450185748]
    source_random:
      rows: 1859
      success_rate: 0.8682087143625605
      learned:
        roc_auc: 0.7952203929899098
        precision_top_10%: 1.0
        precision_top_20%: 0.9973118279569892
        roc_auc_ci95: [0.7679588355633463, 0.8180840209569555]
      analytic:
        roc_auc: 0.6767759148268973
        precision_top_10%: 0.9354838709677419
        precision_top_20%: 0.9354838709677419
        roc_auc_ci95: [0.6448278397830008, 0.7100943447970055]
  mean:
    rule: "(1 - w) analytic + w calibrated network"
    weight: 0.5
    val_scenes:
      rows: 1081
      roc_auc: 0.750620347394541
      precision_top_10%: 0.963302752293578
      precision_top_20%: 0.9723502304147466
    heldout_objects:
      rows: 638
      roc_auc: 0.7898261151312237
      precision_top_10%: 1.0
      precision_top_20%: 1.0
  distillation_val:
    views: 50
    mae_feasible: 0.5783083261320803
    mean_output_infeasible: 0.04844157374037266
calibration:
  rule: "quantile map of the network's qualities onto the analytic model's, over the feasible bins of the training views; linear between knots"
  bins: 813129
  network: [1.0e-06, 0.009587, 0.022286, 0.0353, 0.047976, 0.060172, 0.072016, 0.083844, 0.095658, 0.107697, 0.119934, 0.133018, 0.146604, 0.16127, 0.177311, 0.195181, 0.215373, 0.239514, 0.271377, 0.275219, 0.279212, 0.283579, 0.288109, 0.292862, 0.297857, 0.303272, 0.309089, 0.315401, 0.322411, 0.330155, 0.338474, 0.347732, 0.358776, 0.371495, 0.386658, 0.405891, 0.431599, 0.437607, 0.444702, 0.452334, 0.461236, 0.471331, 0.483487, 0.49899, 0.520748, 0.551802, 0.584255, 0.800236]
  analytic: [0.003922, 0.023529, 0.047059, 0.062745, 0.078431, 0.094118, 0.109804, 0.12549, 0.137255, 0.152941, 0.168627, 0.184314, 0.203922, 0.223529, 0.247059, 0.270588, 0.298039, 0.333333, 0.376471, 0.384314, 0.388235, 0.396078, 0.4, 0.407843, 0.415686, 0.423529, 0.431373, 0.439216, 0.447059, 0.454902, 0.466667, 0.478431, 0.494118, 0.509804, 0.529412, 0.552941, 0.580392, 0.588235, 0.596078, 0.607843, 0.619608, 0.631373, 0.643137, 0.662745, 0.690196, 0.729412, 0.768627, 0.929412]
reference:
  input: "gads-fcq.reference_input.npy"
  output: "gads-fcq.reference_output.npy"
  input_shape: [1, 1, 64, 64]
  output_shape: [1, 256, 16, 16]
  input_source: "light-014 view 1 crop at (row 72, col 192) px"
  normalised: true
created: "2026-12-24T05:57:25Z"
