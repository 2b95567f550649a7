"""The primitive-sampling ball catcher of P1 §9 (ROS-free).

* :mod:`.ball_model`: point mass with quadratic drag, RK4 flight prediction to a height.
* :mod:`.ball_estimator`: ball state from mocap points, drag coefficient fitted online.
* :mod:`.candidates`: catch times x end normals x end thrusts -> catching primitives.
* :mod:`.stopping`: stopping primitives from the catch state (first feasible duration).
* :mod:`.search`: one planning cycle (tests, stopping search, least cost).
* :mod:`.reference`: the chosen plan as a controller trajectory, thinned candidate paths.
* :mod:`.catch_supervisor`: the per-cycle decisions of the catcher node (when to plan, fall back,
  commit to the stop).
"""
from fma_planner.core.catcher.ball_estimator import (BallEstimate, BallEstimator,
                                                      BallEstimatorConfig)
from fma_planner.core.catcher.ball_model import BallFlight, BallModel, predict_flight
from fma_planner.core.catcher.candidates import (CatchCandidates, build_candidates, catch_times,
                                                  end_normals)
from fma_planner.core.catcher.config import CatcherConfig
from fma_planner.core.catcher.search import CatchPlan, SearchResult, SearchStats, plan_catch
from fma_planner.core.catcher.stopping import StopResult, search_stops

__all__ = ['BallEstimate', 'BallEstimator', 'BallEstimatorConfig', 'BallFlight', 'BallModel',
           'CatchCandidates', 'CatchPlan', 'CatcherConfig', 'SearchResult', 'SearchStats',
           'StopResult', 'build_candidates', 'catch_times', 'end_normals', 'plan_catch',
           'predict_flight', 'search_stops']
