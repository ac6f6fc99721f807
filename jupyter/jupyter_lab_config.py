# JupyterLab settings of the workbook, used when this folder is the Jupyter configuration folder:
#
#     JUPYTER_CONFIG_DIR=jupyter .venv/bin/jupyter lab notebooks/
#
# custom/custom.css right-aligns the Persian text of the notebooks (JupyterLab's own stylesheet
# left-aligns every paragraph, whatever its dir="rtl" says).
c = get_config()  # noqa: F821 (Jupyter puts get_config into this file's namespace)
c.LabApp.custom_css = True
