"""Hand specs (YAML) and composed URDFs, installed as the ``handplan.robots`` package data."""
