//! The bounded set of live sessions: at most [`Limits::sessions`], each dropped after
//! [`Limits::idle`] without a request; when full, a new session takes the place of the one
//! idle longest if that one has been idle at least [`Limits::evict_after`], else it is
//! refused.

use super::Session;
use crate::api::ApiError;
use crate::limits::Limits;
use std::collections::HashMap;
use std::hash::{BuildHasher, Hasher};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Instant;

/// A session shared between requests; requests to one session run one at a time.
pub type SessionHandle = Arc<Mutex<Session>>;

struct Entry {
    session: SessionHandle,
    last_used: Instant,
}

/// Live sessions by id.
pub struct Sessions {
    map: Mutex<HashMap<String, Entry>>,
    limits: Limits,
}

impl Sessions {
    /// An empty store with `limits`.
    pub fn new(limits: Limits) -> Sessions {
        Sessions { map: Mutex::new(HashMap::new()), limits }
    }

    fn lock(&self) -> MutexGuard<'_, HashMap<String, Entry>> {
        // the map holds no invariant a panicking holder could break half-way
        self.map.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// Drops the sessions idle longer than the limit; returns how many are left.
    pub fn expire(&self) -> usize {
        let mut map = self.lock();
        let idle = self.limits.idle;
        map.retain(|_, e| e.last_used.elapsed() < idle);
        map.len()
    }

    /// Makes room for one more session, or says why not.
    pub fn reserve(&self) -> Result<(), ApiError> {
        if self.expire() < self.limits.sessions {
            return Ok(());
        }
        let mut map = self.lock();
        let oldest = map.iter().min_by_key(|(_, e)| e.last_used).map(|(k, e)| (k.clone(), e.last_used.elapsed()));
        match oldest {
            Some((id, idle)) if idle >= self.limits.evict_after => {
                map.remove(&id);
                Ok(())
            }
            _ => Err(ApiError::busy(format!(
                "too many sessions ({} open, the limit); close a tab, or wait: a session idle for {} s can be replaced, and one idle for {} min is closed",
                map.len(),
                self.limits.evict_after.as_secs(),
                self.limits.idle.as_secs() / 60
            ))),
        }
    }

    /// Stores `session` under a new random id, returned.
    pub fn insert(&self, session: Session) -> Result<String, ApiError> {
        self.reserve()?;
        let id = new_id();
        let mut map = self.lock();
        if map.len() >= self.limits.sessions {
            return Err(ApiError::busy(format!("too many sessions ({} open, the limit)", map.len())));
        }
        map.insert(id.clone(), Entry { session: Arc::new(Mutex::new(session)), last_used: Instant::now() });
        Ok(id)
    }

    /// The session `id`, marked as used now.
    pub fn get(&self, id: &str) -> Result<SessionHandle, ApiError> {
        let mut map = self.lock();
        match map.get_mut(id) {
            Some(e) if e.last_used.elapsed() < self.limits.idle => {
                e.last_used = Instant::now();
                Ok(e.session.clone())
            }
            Some(_) => {
                map.remove(id);
                Err(expired(id))
            }
            None => Err(expired(id)),
        }
    }

    /// Closes session `id`; whether it existed.
    pub fn remove(&self, id: &str) -> bool {
        self.lock().remove(id).is_some()
    }

    /// Number of live sessions (expired ones included until the next expiry pass).
    pub fn len(&self) -> usize {
        self.lock().len()
    }

    /// Whether no session is live.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

fn expired(id: &str) -> ApiError {
    ApiError::not_found(format!(
        "no session '{}' (closed, expired after being idle, or never opened); reload the page or POST /api/sessions",
        id.chars().take(40).collect::<String>()
    ))
}

/// 128 random bits as hex, from the standard library's randomly keyed hasher.
fn new_id() -> String {
    let word = |salt: u64| {
        let mut h = std::collections::hash_map::RandomState::new().build_hasher();
        h.write_u64(salt);
        h.write_u128(std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos()));
        h.finish()
    };
    format!("{:016x}{:016x}", word(1), word(2))
}
