# The metadata lives in pyproject.toml; this file only declares the small C
# extension (linegeo/_ext/core.c), which setuptools cannot take from there.
from setuptools import Extension, setup

setup(
    ext_modules=[
        Extension(
            "linegeo._core",
            sources=["linegeo/_ext/core.c"],
            extra_compile_args=["-O3", "-std=c99", "-fopenmp"],
            extra_link_args=["-fopenmp"],
            libraries=["m"],
        )
    ]
)
