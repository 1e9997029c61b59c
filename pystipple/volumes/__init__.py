"""Label and intensity volumes: the volume model, file readers, packaged data sets, derived structures, the neck phantom."""
