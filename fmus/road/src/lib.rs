//! RoadDisturbance FMU: the model lives in `suspension_models::road`, the FMI plumbing in `fmu_template`.
fmu_template::export_fmu!(suspension_models::road::Road);
