# motl_core: pure algorithms and types. No I/O, threads, logging or YAML.
add_library(motl_core STATIC
  src/clock_sync.cpp
  src/detection.cpp
  src/height_filter.cpp
  src/euclidean_clustering.cpp
  src/euclidean_clustering_pcl.cpp
  src/adaptive_clustering.cpp
  src/ring_merge.cpp
  src/cluster_features.cpp
  src/volume_filter.cpp
  src/person_split.cpp
  src/static_map.cpp
  src/detector3d.cpp
  src/odometry.cpp
  src/track_filter.cpp
  src/assignment.cpp
  src/tracker.cpp
  src/frame_merger.cpp
  src/track_birth.cpp
  src/label_generator.cpp
  src/average_precision.cpp
  src/binary_codec.cpp
  src/feature_scaling.cpp
  src/svm_model.cpp
  src/svm_training.cpp
  src/model_codec.cpp
  src/batch_learner.cpp
  src/learner_state_codec.cpp
  src/training_request_codec.cpp
  src/leg_features.cpp
  src/leg_classifier.cpp
  src/leg_forest_training.cpp
  src/leg_detector.cpp
  src/upper_body_template.cpp
  src/laser_scan_codec.cpp
  src/depth_frame_codec.cpp
  src/revolution_codec.cpp
  src/upper_body_rois.cpp
  src/upper_body_detector.cpp
)
target_include_directories(motl_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(motl_core PUBLIC Eigen3::Eigen)
# libsvm: the classifier (svm_model.cpp, svm_training.cpp); no core header includes it.
target_link_libraries(motl_core PRIVATE motl_libsvm)
motl_warnings(motl_core)
# PCL: only the clustering oracle (euclidean_clustering_pcl.cpp); no core header includes it.
# SYSTEM keeps PCL's own warnings out of ours.
target_include_directories(motl_core SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(motl_core PRIVATE ${PCL_LIBRARIES})
