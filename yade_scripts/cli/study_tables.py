"""Write the study's parameter tables (``yade_scripts/tables/study*.table``) from the grid
in ``yade_scripts.core.study``: ``python3 -m yade_scripts.cli.study_tables``."""
import os

from yade_scripts.core import study

if __name__ == "__main__":
    study.write_tables()
    for name in study.TABLES:
        print(os.path.normpath(os.path.join(study.FOLDER, name)))
