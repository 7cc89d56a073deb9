//! `GET /health`: the daemon's and the catalogue's state.

use super::*;

pub(super) async fn health(State(state): State<Shared>) -> Response {
    let store_ok = state.registry.ping().await;
    // Answering reads is not enough: a store that cannot record is degraded.
    let writable = match &store_ok {
        Ok(_) => state.registry.store().check_writable().await,
        Err(_) => Ok(()),
    };
    let status = match (&store_ok, &writable) {
        (Err(_), _) => "unavailable",
        (Ok(_), Err(_)) => "degraded",
        (Ok(_), Ok(())) => "ok",
    };
    if let Err(e) = &store_ok {
        tracing::error!(error = %e, "health check: the catalogue does not answer");
    }
    if let Err(e) = &writable {
        tracing::error!(error = %e, "health check: the store cannot record");
    }
    let problem = writable.as_ref().err().map(|e| e.to_string());
    let body = serde_json::json!({
        "status": if status == "ok" && !state.stopping.load(Ordering::Relaxed) { "ok" } else { "degraded" },
        "version": env!("CARGO_PKG_VERSION"),
        "store": {
            "status": status,
            "problem": problem,
            "data_dir": state.registry.store().data_dir(),
        },
        "live_sessions": state.live.len(),
        "started_at_ms": state.started_at_ms,
        "auth": state.config.token.is_some(),
        "nightly": state.config.nightly.as_ref().map(|c| c.to_string()),
        "nightly_next": state
            .config
            .nightly
            .as_ref()
            .and_then(|c| c.next_after_ms(touchline_store::time::now_ms()))
            .map(touchline_store::time::format_ms),
    });
    let code = if store_ok.is_ok() {
        StatusCode::OK
    } else {
        StatusCode::SERVICE_UNAVAILABLE
    };
    (code, Json(body)).into_response()
}
