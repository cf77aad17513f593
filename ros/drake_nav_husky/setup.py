from glob import glob

from setuptools import setup

package_name = "drake_nav_husky"

setup(
    name=package_name,
    version="0.1.0",
    packages=[package_name],
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{package_name}"]),
        (f"share/{package_name}", ["package.xml"]),
        (f"share/{package_name}/launch", glob("launch/*.launch.py")),
        (f"share/{package_name}/config", glob("config/*.yaml")),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="drake_nav",
    maintainer_email="drake-nav@example.com",
    description="LCM <-> ROS 2 relay between drake_nav and a Clearpath Husky A200",
    license="BSD-3-Clause",
    entry_points={"console_scripts": [f"relay = {package_name}.relay_node:main"]},
)
