-- wrk script: POST a scenario document to /v1/simulations.
-- The document is taken from the environment variable SCENARIO (default: {}, the paper).
wrk.method = "POST"
wrk.headers["Content-Type"] = "application/json"
wrk.body = os.getenv("SCENARIO") or "{}"
