//! SuspensionPlant FMU: the model lives in `suspension_models::plant`, the FMI plumbing in `fmu_template`.
fmu_template::export_fmu!(suspension_models::plant::Plant);
