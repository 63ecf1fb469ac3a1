"""Reading training runs back from MLflow and comparing curricula (``quadcurr compare``)."""
